// DDS-Security credentials: made with the openssl command line, checked with the OpenSSL library.
#include "fusion/runtime/security.hpp"

#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace fusion::runtime {

namespace fs = std::filesystem;

const char* toString(Protection p) {
  switch (p) {
    case Protection::kNone:
      return "none";
    case Protection::kSign:
      return "sign";
    case Protection::kEncrypt:
      return "encrypt";
  }
  return "?";
}

SecurityFiles securityFiles(const std::string& dir, const std::string& kind,
                            const std::string& node) {
  const fs::path d(dir), id = d / kind / node;
  SecurityFiles f;
  f.identity_ca = (d / "ca.cert.pem").string();
  f.permissions_ca = f.identity_ca;
  f.governance = (d / "governance.p7s").string();
  f.certificate = (id / "cert.pem").string();
  f.private_key = (id / "key.pem").string();
  f.permissions = (id / "permissions.p7s").string();
  return f;
}

std::string securitySubject(const std::string& vehicle, const std::string& node) {
  return "CN=" + vehicle + "." + node + ",O=fusion";
}

std::map<std::string, NodeTopics> topicGraph(const LaunchConfig& cfg) {
  std::map<std::string, NodeTopics> g;
  for (const auto& n : cfg.nodes) {
    NodeTopics& t = g[n.name];
    for (const auto& name : n.components) {
      const ComponentConfig& cc = cfg.components.at(name);
      for (const auto& b : cc.topics)
        (b.direction == Direction::kPublish ? t.publish : t.subscribe).insert(b.topic);
      t.subscribe.insert(cc.by_name_subscriptions.begin(), cc.by_name_subscriptions.end());
      if (cc.heartbeat_period_s > 0) t.publish.insert(cc.heartbeat_topic);
    }
    if (usesRos2(cfg)) t.publish.insert(kRos2DiscoveryTopic);  // Node::announceRos2Nodes
  }
  return g;
}

namespace {

const char* kindXml(Protection p) {
  return p == Protection::kEncrypt ? "ENCRYPT" : p == Protection::kSign ? "SIGN" : "NONE";
}

std::string isoUtc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string topicRule(const std::string& expr, Protection data, Protection discovery) {
  std::ostringstream x;
  const char* on = discovery == Protection::kNone ? "false" : "true";
  x << "        <topic_rule>\n"
    << "          <topic_expression>" << expr << "</topic_expression>\n"
    << "          <enable_discovery_protection>" << on << "</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>" << on << "</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>" << kindXml(data) << "</metadata_protection_kind>\n"
    << "          <data_protection_kind>" << kindXml(data) << "</data_protection_kind>\n"
    << "        </topic_rule>\n";
  return x.str();
}

const char* kDomains =
    "        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n";

// ---- the openssl command line ----

std::string readAll(int fd) {
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  return out;
}

void openssl(const std::vector<std::string>& args) {
  // Everything the child needs is built before fork: a process with other threads (a benchmark
  // that ran DDS) may only make async-signal-safe calls between fork and exec.
  std::string prog = "openssl";
  std::vector<char*> argv;
  argv.push_back(prog.data());
  for (const auto& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::dup2(pipefd[1], 1);
    ::dup2(pipefd[1], 2);
    ::execvp("openssl", argv.data());
    const char msg[] = "cannot run openssl: is Debian's openssl package installed?\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(pipefd[1]);
  const std::string out = readAll(pipefd[0]);
  ::close(pipefd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args)
      cmd += " " + a;
    throw std::runtime_error("security init: `" + cmd + "` failed:\n" + out);
  }
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << text;
  if (!f) throw std::runtime_error("security init: cannot write " + p.string());
}

void makeIdentity(const fs::path& dir, const fs::path& ca, const std::string& subject_rfc2253,
                  const std::string& permissions, int days) {
  fs::create_directories(dir);
  const std::string key = (dir / "key.pem").string(), csr = (dir / "cert.csr").string();
  // "CN=a,O=b" (RFC 2253, most specific first) -> "/O=b/CN=a" for openssl req.
  std::vector<std::string> parts;
  std::stringstream ss(subject_rfc2253);
  for (std::string p; std::getline(ss, p, ',');)
    parts.push_back(p);
  std::string subj;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it)
    subj += "/" + *it;
  openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key});
  ::chmod(key.c_str(), 0600);
  openssl({"req", "-new", "-key", key, "-subj", subj, "-out", csr});
  openssl({"x509", "-req", "-in", csr, "-CA", (ca / "ca.cert.pem").string(), "-CAkey",
           (ca / "ca.key.pem").string(), "-CAcreateserial", "-CAserial", (ca / "ca.srl").string(),
           "-days", std::to_string(days), "-sha256", "-out", (dir / "cert.pem").string()});
  fs::remove(csr);
  writeText(dir / "permissions.xml", permissions);
  openssl({"smime", "-sign", "-in", (dir / "permissions.xml").string(), "-text", "-out",
           (dir / "permissions.p7s").string(), "-signer", (ca / "ca.cert.pem").string(), "-inkey",
           (ca / "ca.key.pem").string()});
}

// ---- OpenSSL library checks ----

struct Freer {
  void operator()(X509* p) const { X509_free(p); }
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(BIO* p) const { BIO_free(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
};
template <class T>
using Owned = std::unique_ptr<T, Freer>;

std::string opensslError() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (") + buf + ")";
}

// A readable regular file, else why not.
std::string fileProblem(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return path + ": missing";
  if (!fs::is_regular_file(path, ec)) return path + ": not a regular file";
  if (::access(path.c_str(), R_OK) != 0) return path + ": not readable";
  return "";
}

Owned<X509> readCertificate(const std::string& path, std::string& why) {
  if (why = fileProblem(path); !why.empty()) return nullptr;
  Owned<BIO> bio(BIO_new_file(path.c_str(), "r"));
  Owned<X509> cert(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!cert) why = path + ": not a PEM certificate" + opensslError();
  return cert;
}

std::string subjectOf(X509* cert) {
  Owned<BIO> mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// Verifies `cert` against the trusted `ca` (signature, validity period); "" when fine.
std::string verifyAgainst(X509* ca, X509* cert) {
  Owned<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Owned<X509_STORE_CTX> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return "";
  return X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
}

// The content of an S/MIME document signed by `ca`, or "" with `why` set.
std::string signedContent(const std::string& path, X509* ca, std::string& why) {
  if (why = fileProblem(path); !why.empty()) return "";
  Owned<BIO> in(BIO_new_file(path.c_str(), "r"));
  BIO* content = nullptr;
  Owned<PKCS7> p7(in ? SMIME_read_PKCS7(in.get(), &content) : nullptr);
  Owned<BIO> content_owner(content);
  if (!p7) {
    why = path + ": not an S/MIME signed document" + opensslError();
    return "";
  }
  STACK_OF(X509)* signers = sk_X509_new_null();
  sk_X509_push(signers, ca);
  Owned<BIO> out(BIO_new(BIO_s_mem()));
  const int ok = PKCS7_verify(p7.get(), signers, nullptr, content, out.get(),
                              PKCS7_TEXT | PKCS7_NOINTERN | PKCS7_NOVERIFY);
  sk_X509_free(signers);
  if (ok != 1) {
    why = path + ": its signature does not verify with the CA certificate (altered, or signed " +
          "by another CA)" + opensslError();
    return "";
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  std::string text(data, static_cast<std::size_t>(n));
  text.erase(std::remove(text.begin(), text.end(), '\r'), text.end());  // S/MIME's CRLF
  return text;
}

std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  for (std::size_t p = xml.find(open); p != std::string::npos; p = xml.find(open, p)) {
    const std::size_t b = p + open.size(), e = xml.find(close, b);
    if (e == std::string::npos) break;
    out.push_back(xml.substr(b, e - b));
    p = e + close.size();
  }
  return out;
}

std::set<std::string> grantedTopics(const std::string& xml, const std::string& section) {
  std::set<std::string> out;
  for (const auto& block : elements(xml, section))
    for (const auto& t : elements(block, "topic"))
      out.insert(t);
  return out;
}

}  // namespace

std::string governanceXml(const LaunchConfig& cfg) {
  std::map<std::string, QosRole> classes;
  for (const auto& [inst, cc] : cfg.components) {
    for (const auto& b : cc.topics)
      classes.emplace(b.topic, b.topic_class);
    if (cc.heartbeat_period_s > 0) classes.emplace(cc.heartbeat_topic, QosRole::kHealth);
  }
  const SecurityConfig& s = cfg.security;
  Protection strongest = Protection::kNone;
  for (const auto& [role, p] : s.protection)
    if (static_cast<int>(p) > static_cast<int>(strongest)) strongest = p;
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Made by `fusion security init` for vehicle " << cfg.vehicle << ". -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n"
    << "    <domain_rule>\n"
    << kDomains << "      <allow_unauthenticated_participants>false"
    << "</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>" << kindXml(s.discovery)
    << "</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>" << kindXml(s.discovery)
    << "</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>" << kindXml(s.rtps) << "</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n";
  for (const auto& [topic, role] : classes)
    x << topicRule(topic, s.protection.at(role), s.discovery);
  x << topicRule("*", strongest, s.discovery)  // any other topic: denied unless permitted
    << "      </topic_access_rules>\n"
    << "    </domain_rule>\n"
    << "  </domain_access_rules>\n"
    << "</dds>\n";
  return x.str();
}

std::string permissionsXml(const std::string& subject, const NodeTopics& topics, int days) {
  const std::time_t now = std::time(nullptr);
  std::ostringstream x;
  auto section = [&](const char* tag, const std::set<std::string>& list) {
    if (list.empty()) return;
    x << "        <" << tag << ">\n          <topics>\n";
    for (const auto& t : list)
      x << "            <topic>" << t << "</topic>\n";
    x << "          </topics>\n        </" << tag << ">\n";
  };
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Made by `fusion security init`. -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n"
    << "    <grant name=\"" << subject.substr(3, subject.find(',') - 3) << "\">\n"
    << "      <subject_name>" << subject << "</subject_name>\n"
    << "      <validity>\n"
    // An hour back: a host whose clock is a little behind the one that made the file.
    << "        <not_before>" << isoUtc(now - 3600) << "</not_before>\n"
    << "        <not_after>" << isoUtc(now + static_cast<std::time_t>(days) * 86400)
    << "</not_after>\n"
    << "      </validity>\n"
    << "      <allow_rule>\n"
    << "  " << kDomains;
  section("publish", topics.publish);
  section("subscribe", topics.subscribe);
  x << "      </allow_rule>\n"
    << "      <default>DENY</default>\n"
    << "    </grant>\n"
    << "  </permissions>\n"
    << "</dds>\n";
  return x.str();
}

void initSecurity(const LaunchConfig& cfg, const SecurityInitOptions& opts,
                  std::ostream& progress) {
  if (opts.days < 1) throw std::runtime_error("security init: --days must be at least 1");
  const fs::path out(opts.out_dir);
  fs::create_directories(out);
  ::chmod(out.c_str(), 0700);
  const fs::path ca_key = out / "ca.key.pem", ca_cert = out / "ca.cert.pem";
  if (fs::exists(ca_key) && fs::exists(ca_cert)) {
    progress << "keeping the CA in " << out.string() << "\n";
  } else {
    openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out",
             ca_key.string()});
    ::chmod(ca_key.c_str(), 0600);
    openssl({"req", "-x509", "-new", "-key", ca_key.string(), "-sha256", "-days",
             std::to_string(opts.days), "-subj", "/O=fusion/CN=" + cfg.vehicle + " CA", "-out",
             ca_cert.string()});
    progress << "made the CA " << ca_cert.string() << "\n";
  }
  writeText(out / "governance.xml", governanceXml(cfg));
  openssl({"smime", "-sign", "-in", (out / "governance.xml").string(), "-text", "-out",
           (out / "governance.p7s").string(), "-signer", ca_cert.string(), "-inkey",
           ca_key.string()});
  progress << "signed the governance (rtps " << toString(cfg.security.rtps) << ", discovery "
           << toString(cfg.security.discovery) << ")\n";
  const auto graph = topicGraph(cfg);
  for (const auto& [node, topics] : graph) {
    makeIdentity(out / "nodes" / node, out, securitySubject(cfg.vehicle, node),
                 permissionsXml(securitySubject(cfg.vehicle, node), topics, opts.days), opts.days);
    progress << "identity of node " << node << ": publishes " << topics.publish.size()
             << " topics, subscribes to " << topics.subscribe.size() << "\n";
  }
  if (fs::is_directory(out / "nodes"))
    for (const auto& e : fs::directory_iterator(out / "nodes"))
      if (!graph.count(e.path().filename().string())) {
        fs::remove_all(e.path());
        progress << "removed the identity of " << e.path().filename().string()
                 << ", a node this file no longer has\n";
      }
  NodeTopics all;
  for (const auto& [node, topics] : graph) {
    all.subscribe.insert(topics.publish.begin(), topics.publish.end());
    all.subscribe.insert(topics.subscribe.begin(), topics.subscribe.end());
  }
  makeIdentity(out / "tools" / "inspect", out, securitySubject(cfg.vehicle, "inspect"),
               permissionsXml(securitySubject(cfg.vehicle, "inspect"), all, opts.days), opts.days);
  progress << "identity of the inspecting tools (fusion topics/echo --launch): subscribes to "
           << all.subscribe.size() << " topics, publishes none\n";
}

namespace {

// The per-identity checks; `who` names it in messages, `expected_subject` "" skips that check.
// When fine, `permissions` holds the verified content of the permissions document.
std::string identityProblem(const SecurityFiles& f, const std::string& who,
                            const std::string& expected_subject, std::string& permissions) {
  std::string why;
  Owned<X509> ca = readCertificate(f.identity_ca, why);
  if (!ca) return why;
  if (const std::string v = verifyAgainst(ca.get(), ca.get()); !v.empty())
    return f.identity_ca + ": the CA certificate is not usable: " + v;
  Owned<X509> cert = readCertificate(f.certificate, why);
  if (!cert) return who + ": " + why;
  if (const std::string v = verifyAgainst(ca.get(), cert.get()); !v.empty())
    return who + ": " + f.certificate + ": " + v + " (against the CA " + f.identity_ca + ")";
  const std::string subject = subjectOf(cert.get());
  if (!expected_subject.empty() && subject != expected_subject)
    return who + ": " + f.certificate + ": is the identity of '" + subject + "', not '" +
           expected_subject + "'";
  if (why = fileProblem(f.private_key); !why.empty()) return who + ": " + why;
  {
    Owned<BIO> bio(BIO_new_file(f.private_key.c_str(), "r"));
    Owned<EVP_PKEY> key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr)
                            : nullptr);
    if (!key) return who + ": " + f.private_key + ": not a PEM private key" + opensslError();
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      return who + ": " + f.private_key + ": is not the key of " + f.certificate;
    }
  }
  Owned<X509> pca = readCertificate(f.permissions_ca, why);
  if (!pca) return why;
  if (signedContent(f.governance, pca.get(), why); !why.empty()) return why;
  permissions = signedContent(f.permissions, pca.get(), why);
  if (!why.empty()) return who + ": " + why;
  const std::string& perms = permissions;
  // The readable copy beside it must say what is signed: an edited permissions.xml changes
  // nothing that DDS enforces (it reads the .p7s) but misleads whoever reads it.
  if (const fs::path plain = fs::path(f.permissions).replace_extension(".xml"); fs::exists(plain)) {
    std::ifstream in(plain, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.erase(std::remove(text.begin(), text.end(), '\r'), text.end());
    if (text != perms)
      return who + ": " + plain.string() + " is not what " + f.permissions +
             " signs (edited after signing?): DDS enforces the signed one; re-run `fusion "
             "security init` or remove the copy";
  }
  // A CA's private key among a node's credentials: whoever has them could mint identities.
  if (const fs::path dir = fs::path(f.private_key).parent_path(); fs::is_directory(dir)) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (!e.is_regular_file() || e.path() == fs::path(f.private_key)) continue;
      Owned<BIO> bio(BIO_new_file(e.path().c_str(), "r"));
      Owned<EVP_PKEY> key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr)
                              : nullptr);
      ERR_clear_error();
      if (key && (X509_check_private_key(ca.get(), key.get()) == 1 ||
                  X509_check_private_key(pca.get(), key.get()) == 1)) {
        ERR_clear_error();
        return who + ": " + e.path().string() +
               " is the CA's private key, among the node's credentials: whoever has them can "
               "make identities and permissions; keep it only where `fusion security init` runs";
      }
      ERR_clear_error();
    }
  }
  const auto subjects = elements(perms, "subject_name");
  if (subjects.empty() || subjects[0] != subject)
    return who + ": " + f.permissions + ": grants '" + (subjects.empty() ? "" : subjects[0]) +
           "', not the certificate's subject '" + subject + "'";
  const auto not_after = elements(perms, "not_after");
  if (!not_after.empty() && not_after[0] < isoUtc(std::time(nullptr)))
    return who + ": " + f.permissions + ": expired on " + not_after[0] + " UTC";
  return "";
}

}  // namespace

std::string checkIdentity(const SecurityFiles& files) {
  std::string permissions;
  return identityProblem(files, "identity", "", permissions);
}

std::vector<std::string> securityWarnings(const LaunchConfig& cfg) {
  std::vector<std::string> out;
  if (!cfg.security.enabled) return out;
  const fs::path key = fs::path(cfg.security.directory) / "ca.key.pem";
  std::error_code ec;
  if (fs::exists(key, ec))
    out.push_back("the CA's private key " + key.string() +
                  " is in the credentials folder the nodes read: whoever can read the folder can "
                  "make identities and permissions. Keep it only where `fusion security init` "
                  "runs; deploy the folder without it");
  return out;
}

std::vector<ConfigIssue> checkSecurity(const LaunchConfig& cfg) {
  std::vector<ConfigIssue> out;
  const SecurityConfig& s = cfg.security;
  if (!s.enabled) return out;
  auto add = [&](const std::string& rule) {
    out.push_back({cfg.file, s.line, s.column, "security.directory", rule, s.directory});
  };
  const std::string init =
      " (make it with `fusion security init " + cfg.file + " --out " + s.directory + "`)";
  std::error_code ec;
  if (!fs::is_directory(s.directory, ec)) {
    add("no such folder" + init);
    return out;
  }
  {
    const SecurityFiles any = securityFiles(s.directory, "nodes", "");
    std::string why;
    Owned<X509> ca = readCertificate(any.permissions_ca, why);
    if (!ca) {
      add(why + init);
      return out;
    }
    const std::string gov = signedContent(any.governance, ca.get(), why);
    if (!why.empty())
      add(why + init);
    else if (gov != governanceXml(cfg))
      add(any.governance +
          " is not the governance this file needs (its topics or security.protection changed?)" +
          init);
  }
  const auto graph = topicGraph(cfg);
  for (const auto& [node, topics] : graph) {
    const SecurityFiles f = securityFiles(s.directory, "nodes", node);
    const std::string who = "node " + node;
    if (!fs::is_directory(fs::path(f.certificate).parent_path(), ec)) {
      add(who + " has no identity: " + fs::path(f.certificate).parent_path().string() +
          " is missing" + init);
      continue;
    }
    std::string perms;
    if (const std::string why = identityProblem(f, who, securitySubject(cfg.vehicle, node), perms);
        !why.empty()) {
      add(why);
      continue;
    }
    for (const auto& [section, need] :
         {std::pair{std::string("publish"), &topics.publish}, {"subscribe", &topics.subscribe}}) {
      const auto granted = grantedTopics(perms, section);
      for (const auto& t : *need)
        if (!granted.count(t)) {
          add(who + ": " + f.permissions + " does not let it " + section + " '" + t +
              "' (the launch file changed since the init?)" + init);
          break;
        }
    }
  }
  if (fs::is_directory(fs::path(s.directory) / "nodes", ec))
    for (const auto& e : fs::directory_iterator(fs::path(s.directory) / "nodes", ec))
      if (!graph.count(e.path().filename().string()))
        add("identity " + e.path().string() +
            " is for no node of this file: remove it (a valid identity that nothing runs is a "
            "credential to lose)" +
            init);
  return out;
}

}  // namespace fusion::runtime
