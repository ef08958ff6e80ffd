# fusion::live — watching a running vehicle: the Foxglove WebSocket protocol (protocol.hpp,
# subscriptions.hpp), a client's bounded send queue (send_queue.hpp), the server (server.hpp,
# Boost.Beast: Debian's libboost-dev, header-only) and the dashboard's model (dashboard.hpp,
# track.hpp). JSON through nlohmann-json (nlohmann-json3-dev, header-only). No DDS.
find_package(Boost 1.70 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
fusion_library(NAME live
               SOURCES src/protocol.cpp src/subscriptions.cpp src/send_queue.cpp src/server.cpp
                       src/track.cpp src/dashboard.cpp
               PUBLIC_DEPS fusion::nav
               PRIVATE_DEPS Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
