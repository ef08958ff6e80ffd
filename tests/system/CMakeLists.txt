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
# Network faults on the federated vehicle over four namespace hosts: 10 % loss on one local's
# link (nftables), a 10 s partition of one local's host, a 5 s SIGSTOP of the master, the sensors
# node killed and restarted with --rejoin; recovery
# times and memory reported (about 3 min of real time, little CPU). RUN_SERIAL: a real-time
# vehicle on a machine saturated by the Monte Carlos and the fuzz build loses samples as late
# (the synchronizer's max_wait_ms is wall time) and would test the machine, not the faults.
add_test(NAME system_network_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/network_faults.sh $<TARGET_FILE:fusion>
                 ${PROJECT_SOURCE_DIR}/tests/launch/federated_hosts.yaml)
set_tests_properties(system_network_faults PROPERTIES LABELS system TIMEOUT 420
                     SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# A stopped source waited for, a killed one ending the sink with a problem, across two hosts.
add_test(NAME system_two_hosts_netns_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts.sh $<TARGET_FILE:fusion>
                 ${PROJECT_SOURCE_DIR}/tests/launch/two_hosts.yaml faults)
set_tests_properties(system_two_hosts_netns_faults PROPERTIES LABELS system TIMEOUT 150
                     SKIP_RETURN_CODE 77)
