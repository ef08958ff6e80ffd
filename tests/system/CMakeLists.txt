# Processes on several hosts: network namespaces joined by veth pairs, made and removed by the
# test itself. Skipped (not failed) where the machine does not allow namespaces.
add_test(NAME system_two_hosts_netns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts.sh $<TARGET_FILE:fusion>
                 ${PROJECT_SOURCE_DIR}/tests/launch/two_hosts.yaml)
set_tests_properties(system_two_hosts_netns PROPERTIES LABELS system TIMEOUT 120 SKIP_RETURN_CODE 77)
# The same two hosts with DDS-Security: credentials made by `fusion security init`, an outsider
# on host B receives nothing, the inspecting identity reads the relayed samples.
add_test(NAME system_two_hosts_netns_secured
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts.sh $<TARGET_FILE:fusion>
                 ${PROJECT_SOURCE_DIR}/tests/launch/two_hosts.yaml secure)
set_tests_properties(system_two_hosts_netns_secured PROPERTIES LABELS system TIMEOUT 120
                     SKIP_RETURN_CODE 77)
