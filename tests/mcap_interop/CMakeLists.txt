# MCAP against independent tools (Foxglove's @mcap/core and ROS 2 decoders, from this folder's
# lock file: `scripts/dev test` installs them).
add_test(NAME mcap_record_foxglove
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record.sh $<TARGET_FILE:fusion>)
set_tests_properties(mcap_record_foxglove PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME mcap_replay_foxglove
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh $<TARGET_FILE:fusion>)
set_tests_properties(mcap_replay_foxglove PROPERTIES LABELS integration TIMEOUT 600)
add_test(NAME mcap_convert_foxglove
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/convert.sh $<TARGET_FILE:fusion>)
set_tests_properties(mcap_convert_foxglove PROPERTIES LABELS integration TIMEOUT 300)
