# The live view against independent clients (Foxglove's @foxglove/ws-protocol, ws, the ROS 2
# decoders, puppeteer-core with Debian's chromium; this folder's lock file: `scripts/dev test`
# installs them). The dashboard's screenshot is kept in the build's test-artefacts/.
add_test(NAME live_view_clients
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live.sh $<TARGET_FILE:fusion>
                 ${CMAKE_BINARY_DIR}/test-artefacts)
set_tests_properties(live_view_clients PROPERTIES LABELS integration TIMEOUT 400)
