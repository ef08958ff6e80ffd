# Sourced by the test scripts: the shell form of test_domain.hpp. Takes the first DDS domain in
# 100..232 whose lock file this shell can flock (on fd 9, held until the script ends, however it
# ends) and exports it as FUSION_DOMAIN_ID, which `fusion` and every child process obey.
exec 9>/dev/null
for _fusion_d in $(seq 100 232); do
  exec 9>"/tmp/fusion-test-domain-$_fusion_d.lock"
  if flock -n 9; then export FUSION_DOMAIN_ID=$_fusion_d; break; fi
done
unset _fusion_d
[ -n "${FUSION_DOMAIN_ID:-}" ] || { echo "FAIL: no free test domain in 100..232"; exit 1; }
