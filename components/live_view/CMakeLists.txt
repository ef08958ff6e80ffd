# live_view: the Foxglove WebSocket server and the built-in dashboard (web/, compiled in).
set(web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${web}/index.html ${web}/dashboard.js
                                                               ${web}/dashboard.css)
file(READ ${web}/index.html LIVE_INDEX_HTML)
file(READ ${web}/dashboard.js LIVE_DASHBOARD_JS)
file(READ ${web}/dashboard.css LIVE_DASHBOARD_CSS)
foreach(f LIVE_INDEX_HTML LIVE_DASHBOARD_JS LIVE_DASHBOARD_CSS)
  string(FIND "${${f}}" ")fusion_web" bad)
  if(NOT bad EQUAL -1)
    message(FATAL_ERROR "components/live_view/web: a file contains ')fusion_web', the raw string's end")
  endif()
endforeach()
configure_file(web_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp @ONLY)
fusion_component(live_view live_view.cpp live_view_spec.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_include_directories(fusion_component_live_view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(fusion_component_live_view PUBLIC fusion::live fusion::scenario fusion::estimation
                                                        fusion_component_common nlohmann_json::nlohmann_json)
