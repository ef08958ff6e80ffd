#pragma once
// DDS-Security for a vehicle: the credentials `fusion security init` makes from a launch file,
// and the checks `fusion check`, `fusion launch` and every node run on them before a participant
// is created.
//
// Layout of a security folder (the launch file's `security.directory`):
//
//   ca.cert.pem, ca.key.pem     the vehicle's CA: it signs every identity, the governance and
//                               the permissions (keep ca.key.pem off the vehicle once made)
//   governance.xml, .p7s        the domain rule: no unauthenticated participant, join and
//                               per-topic read/write access control on every topic, each topic
//                               class protected as the launch file's `security.protection` says
//   nodes/<node>/cert.pem       one identity per node (CN=<vehicle>.<node>, O=fusion)
//   nodes/<node>/key.pem        its private key (mode 0600)
//   nodes/<node>/permissions.xml, .p7s
//                               publish exactly the topics its components publish (and their
//                               heartbeats), subscribe exactly to what they subscribe to
//   tools/inspect/...           the identity of `fusion topics` / `fusion echo --launch FILE`:
//                               subscribe to every topic of the vehicle, publish nothing
//
// Keys are EC P-256, certificates and signatures SHA-256, made with the `openssl` command line
// (OpenSSL 3, Debian's `openssl` package); the checks use the OpenSSL library (libssl-dev, which
// Fast DDS already needs). Governance and permissions are valid on every domain 0..232.

#include <map>
#include <set>
#include <string>
#include <vector>

#include "fusion/runtime/launch.hpp"

namespace fusion::runtime {

/// The credentials of node `node` (kind "nodes") or tool `node` (kind "tools") in `dir`.
SecurityFiles securityFiles(const std::string& dir, const std::string& kind,
                            const std::string& node);

/// "CN=<vehicle>.<node>,O=fusion": the subject of a node's certificate and permissions grant.
std::string securitySubject(const std::string& vehicle, const std::string& node);

/// What one node publishes and subscribes to, from the launch file's components and heartbeats.
struct NodeTopics {
  std::set<std::string> publish, subscribe;
};
std::map<std::string, NodeTopics> topicGraph(const LaunchConfig& cfg);

/// The governance document for `cfg` (deterministic: the same file gives the same text).
std::string governanceXml(const LaunchConfig& cfg);
/// A permissions document granting `subject` exactly `topics`, valid for `days` from now.
std::string permissionsXml(const std::string& subject, const NodeTopics& topics, int days);

struct SecurityInitOptions {
  std::string out_dir;
  int days = 3650;  // validity of the CA, the identities and the permissions
};
/// Writes the whole security folder for `cfg` into opts.out_dir. An existing CA there is kept
/// (identities, governance and permissions are made again, so a changed topic graph only needs
/// a new init), identities of nodes the file no longer has are removed. Each step is printed on
/// `progress`. Throws std::runtime_error naming the failing openssl command and its output.
void initSecurity(const LaunchConfig& cfg, const SecurityInitOptions& opts, std::ostream& progress);

/// Every problem with `cfg`'s security folder, located at `security.directory` in the launch
/// file: missing or unreadable files, certificates that do not parse, are expired or not signed
/// by the CA, a key that is not the certificate's, a signature that does not verify, a node
/// without an identity, an identity for no node, permissions that do not match the subject or
/// do not grant a topic the node uses, a governance that is not the one this file needs.
/// Empty when the block is absent or everything is right.
std::vector<ConfigIssue> checkSecurity(const LaunchConfig& cfg);
/// What a secured file's credentials folder holds that weakens it, without making it unusable:
/// the CA's private key beside the nodes' credentials. `fusion check` and every node say them.
std::vector<std::string> securityWarnings(const LaunchConfig& cfg);

/// The checks of one participant's credentials (the part of checkSecurity a node on another host
/// can run alone): "" when fine, else a message naming the file and what is wrong with it.
std::string checkIdentity(const SecurityFiles& files);

}  // namespace fusion::runtime
