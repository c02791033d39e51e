#include "security/keystore.hpp"

#include <fmt/format.h>
#include <openssl/bio.h>
#include <openssl/ec.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>

namespace ptsurg::security {

namespace fs = std::filesystem;

namespace {

// ------------------------------------------------------------------ the table
// Topic names as in services/common/topics.hpp (this library knows no DDS).
const char* const kMeasurement = "ptsurg/joint_measurement";
const char* const kEstimate = "ptsurg/state_estimate";
const char* const kActuator = "ptsurg/actuator_command";
const char* const kReference = "ptsurg/reference_command";
const char* const kTruth = "ptsurg/ground_truth";
const char* const kFault = "ptsurg/fault_command";
const char* const kHeartbeat = "ptsurg/heartbeat";
const char* const kAlarm = "ptsurg/alarm";
const char* const kAck = "ptsurg/alarm_ack";
const char* const kSafety = "ptsurg/safety_command";
const char* const kTapMeasurement = "ptsurg/tap/joint_measurement";
const char* const kTapEstimate = "ptsurg/tap/state_estimate";
const char* const kTapActuator = "ptsurg/tap/actuator_command";
const char* const kTapTruth = "ptsurg/tap/ground_truth";

// ------------------------------------------------------------------ OpenSSL RAII
struct Free {
  void operator()(BIO* p) const { BIO_free_all(p); }
  void operator()(X509* p) const { X509_free(p); }
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
template <class T>
using Ptr = std::unique_ptr<T, Free>;

std::string openssl_error() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  return out.empty() ? "unknown OpenSSL error" : out;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw SecurityError(p.string(), "cannot be read (missing? run `ptsurg security init DIR`)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `text` to `p` with `mode` (created, never widened by the umask beyond it).
void write_file(const fs::path& p, const std::string& text, mode_t mode) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) throw SecurityError(p.string(), "cannot be created");
  ::fchmod(fd, mode);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) {
      ::close(fd);
      throw SecurityError(p.string(), "write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw SecurityError(p.string(), "write failed");
}

std::string bio_string(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

Ptr<X509> load_cert(const fs::path& p) {
  const std::string pem = read_file(p);
  Ptr<BIO> b(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Ptr<X509> c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) throw SecurityError(p.string(), "not a PEM certificate (" + openssl_error() + ")");
  return c;
}

Ptr<EVP_PKEY> load_key(const fs::path& p) {
  const std::string pem = read_file(p);
  Ptr<BIO> b(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Ptr<EVP_PKEY> k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) throw SecurityError(p.string(), "not a PEM private key (" + openssl_error() + ")");
  return k;
}

std::string cert_pem(X509* c) {
  Ptr<BIO> b(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(b.get(), c);
  return bio_string(b.get());
}

std::string key_pem(EVP_PKEY* k) {
  Ptr<BIO> b(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr);
  return bio_string(b.get());
}

Ptr<EVP_PKEY> new_key() {
  Ptr<EVP_PKEY> k(EVP_EC_gen("P-256"));
  if (!k) throw SecurityError("(key generation)", openssl_error());
  return k;
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) throw SecurityError("(certificate extension)", openssl_error());
  X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
}

/// A certificate for `key` named `subject` ("CN=..."), signed by `issuer_key`
/// (self-signed when `issuer` is null), valid over [now + nb, now + na].
Ptr<X509> make_cert(EVP_PKEY* key, const std::string& subject, X509* issuer, EVP_PKEY* issuer_key, bool ca,
                    std::chrono::seconds nb, std::chrono::seconds na) {
  Ptr<X509> c(X509_new());
  X509_set_version(c.get(), 2);
  unsigned char serial[16];
  RAND_bytes(serial, sizeof serial);
  serial[0] &= 0x7f;
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(c.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), static_cast<long>(nb.count()));
  X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(na.count()));
  X509_set_pubkey(c.get(), key);
  X509_NAME* name = X509_get_subject_name(c.get());
  // One component per "K=V" of `subject`, in order.
  std::stringstream parts(subject);
  std::string part;
  while (std::getline(parts, part, ',')) {
    const auto eq = part.find('=');
    X509_NAME_add_entry_by_txt(name, part.substr(0, eq).c_str(), MBSTRING_UTF8,
                               reinterpret_cast<const unsigned char*>(part.c_str() + eq + 1), -1, -1, 0);
  }
  X509_set_issuer_name(c.get(), issuer != nullptr ? X509_get_subject_name(issuer) : name);
  X509* iss = issuer != nullptr ? issuer : c.get();
  add_ext(c.get(), iss, NID_subject_key_identifier, "hash");
  if (ca) {
    add_ext(c.get(), iss, NID_basic_constraints, "critical,CA:TRUE");
    add_ext(c.get(), iss, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_ext(c.get(), iss, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(c.get(), iss, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  if (X509_sign(c.get(), issuer_key, EVP_sha256()) == 0) throw SecurityError(subject, openssl_error());
  return c;
}

std::string smime_sign(X509* signer, EVP_PKEY* key, const std::string& text) {
  Ptr<BIO> in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  const int flags = PKCS7_TEXT | PKCS7_DETACHED;
  Ptr<PKCS7> p7(PKCS7_sign(signer, key, nullptr, in.get(), flags));
  if (!p7) throw SecurityError("(S/MIME signature)", openssl_error());
  Ptr<BIO> again(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Ptr<BIO> out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) != 1)
    throw SecurityError("(S/MIME signature)", openssl_error());
  return bio_string(out.get());
}

/// Verifies an S/MIME document against `ca`; returns the signed text.
std::string smime_verify(const fs::path& file, X509* ca, const fs::path& ca_file) {
  const std::string doc = read_file(file);
  Ptr<BIO> in(BIO_new_mem_buf(doc.data(), static_cast<int>(doc.size())));
  BIO* content_raw = nullptr;
  Ptr<PKCS7> p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Ptr<BIO> content(content_raw);
  if (!p7) throw SecurityError(file.string(), "not an S/MIME signed document (" + openssl_error() + ")");
  Ptr<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Ptr<BIO> out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    throw SecurityError(file.string(), fmt::format("signature does not verify against {} (tampered, or signed by "
                                                   "another CA: {})",
                                                   ca_file.string(), openssl_error()));
  return bio_string(out.get());
}

void verify_chain(X509* cert, const fs::path& cert_file, X509* ca, const fs::path& ca_file) {
  Ptr<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Ptr<X509_STORE_CTX> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    throw SecurityError(cert_file.string(), fmt::format("certificate refused against {}: {}", ca_file.string(),
                                                        X509_verify_cert_error_string(err)));
  }
}

std::string xml_time(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

/// "YYYY-MM-DDTHH:MM:SS" (UTC) → time point; nullopt if malformed.
std::optional<std::chrono::system_clock::time_point> parse_xml_time(const std::string& s) {
  std::tm tm{};
  const char* end = strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr) return std::nullopt;
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

/// The text between <tag> and </tag> (first one); nullopt if absent.
std::optional<std::string> element(const std::string& xml, const std::string& tag) {
  const auto a = xml.find("<" + tag + ">");
  if (a == std::string::npos) return std::nullopt;
  const auto from = a + tag.size() + 2;
  const auto b = xml.find("</" + tag + ">", from);
  if (b == std::string::npos) return std::nullopt;
  return xml.substr(from, b - from);
}

const char* const kXmlHead =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n";

const char* const kDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

/// Per-topic protection (docs/security.md, "What is protected"): ENCRYPT where the
/// sample carries operator or clinical text or a safety decision; SIGN (GMAC:
/// integrity and origin, no secrecy) for the high-rate loop samples and their taps.
struct TopicRule {
  const char* expression;
  const char* metadata;
  const char* data;
};
const TopicRule kTopicRules[] = {
    {kMeasurement, "SIGN", "SIGN"},     {kEstimate, "SIGN", "SIGN"},       {kActuator, "SIGN", "SIGN"},
    {kTruth, "SIGN", "SIGN"},           {"ptsurg/tap/*", "SIGN", "SIGN"},  {kReference, "ENCRYPT", "ENCRYPT"},
    {kFault, "ENCRYPT", "ENCRYPT"},     {kSafety, "ENCRYPT", "ENCRYPT"},   {kAlarm, "ENCRYPT", "ENCRYPT"},
    {kAck, "ENCRYPT", "ENCRYPT"},       {kHeartbeat, "ENCRYPT", "ENCRYPT"},
    // Anything else (no such topic today): the strictest rule.
    {"*", "ENCRYPT", "ENCRYPT"},
};

std::string governance_xml() {
  std::string x = kXmlHead;
  x += "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd\">\n";
  x += "  <domain_access_rules>\n    <domain_rule>\n";
  x += fmt::format("      {}\n", kDomains);
  x += "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n";
  x += "      <enable_join_access_control>true</enable_join_access_control>\n";
  x += "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n";
  x += "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n";
  x += "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n";
  x += "      <topic_access_rules>\n";
  for (const auto& r : kTopicRules) {
    x += "        <topic_rule>\n";
    x += fmt::format("          <topic_expression>{}</topic_expression>\n", r.expression);
    x += "          <enable_discovery_protection>true</enable_discovery_protection>\n";
    x += "          <enable_liveliness_protection>true</enable_liveliness_protection>\n";
    x += "          <enable_read_access_control>true</enable_read_access_control>\n";
    x += "          <enable_write_access_control>true</enable_write_access_control>\n";
    x += fmt::format("          <metadata_protection_kind>{}</metadata_protection_kind>\n", r.metadata);
    x += fmt::format("          <data_protection_kind>{}</data_protection_kind>\n", r.data);
    x += "        </topic_rule>\n";
  }
  x += "      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x;
}

std::string permissions_xml(const Grant& g, std::chrono::system_clock::time_point nb,
                            std::chrono::system_clock::time_point na) {
  std::string x = kXmlHead;
  x += "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd\">\n";
  x += "  <permissions>\n";
  x += fmt::format("    <grant name=\"ptsurg_{}\">\n", g.identity);
  x += fmt::format("      <subject_name>{}</subject_name>\n", subject_of(g.identity));
  x += fmt::format("      <validity><not_before>{}</not_before><not_after>{}</not_after></validity>\n", xml_time(nb),
                   xml_time(na));
  x += "      <allow_rule>\n";
  x += fmt::format("        {}\n", kDomains);
  auto topics = [&x](const char* what, const std::vector<std::string>& list) {
    if (list.empty()) return;
    x += fmt::format("        <{}>\n          <topics>\n", what);
    for (const auto& t : list) x += fmt::format("            <topic>{}</topic>\n", t);
    x += fmt::format("          </topics>\n        </{}>\n", what);
  };
  topics("publish", g.publish);
  topics("subscribe", g.subscribe);
  x += "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x;
}

struct Layout {
  fs::path dir;
  fs::path identity_ca() const { return dir / "public" / "identity_ca.cert.pem"; }
  fs::path permissions_ca() const { return dir / "public" / "permissions_ca.cert.pem"; }
  fs::path identity_ca_key() const { return dir / "private" / "identity_ca.key.pem"; }
  fs::path permissions_ca_key() const { return dir / "private" / "permissions_ca.key.pem"; }
  fs::path governance_xml() const { return dir / "governance.xml"; }
  fs::path governance() const { return dir / "governance.p7s"; }
  fs::path enclave(const std::string& id) const { return dir / "enclaves" / id; }
};

void check_private_mode(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) throw SecurityError(p.string(), "missing");
  if ((st.st_mode & 077) != 0)
    throw SecurityError(p.string(), fmt::format("private key readable by others (mode {:04o}; chmod 600 it)",
                                                st.st_mode & 07777));
}

std::chrono::seconds days(int d) { return std::chrono::seconds(86400LL * d); }

}  // namespace

const std::vector<Grant>& grants() {
  static const std::vector<Grant> table = {
      {"plant",
       {kMeasurement, kTruth, kTapMeasurement, kTapTruth, kHeartbeat},
       {kActuator, kSafety, kFault, kHeartbeat}},
      {"estimator", {kEstimate, kTapEstimate, kHeartbeat}, {kMeasurement, kHeartbeat}},
      {"controller", {kActuator, kTapActuator, kHeartbeat}, {kEstimate, kReference, kHeartbeat}},
      {"supervisor",
       {kAlarm, kSafety, kHeartbeat},
       {kTapMeasurement, kTapEstimate, kTapActuator, kTapTruth, kReference, kFault, kAck, kSafety, kHeartbeat}},
      {"launcher", {kHeartbeat}, {kTapMeasurement, kTapEstimate, kTapActuator, kTapTruth, kHeartbeat}},
      // The console also reads the four taps: the browser console's live plots (docs/console.md).
      {"console",
       {kAck, kReference},
       {kAlarm, kSafety, kHeartbeat, kTapMeasurement, kTapEstimate, kTapActuator, kTapTruth}},
      {"drill", {kFault}, {kTruth, kTapTruth, kAlarm, kHeartbeat}},
  };
  return table;
}

std::vector<std::string> identity_names() {
  std::vector<std::string> names;
  for (const auto& g : grants()) names.push_back(g.identity);
  return names;
}

const Grant& grant_of(const std::string& identity) {
  for (const auto& g : grants())
    if (g.identity == identity) return g;
  std::string all;
  for (const auto& n : identity_names()) all += (all.empty() ? "" : ", ") + n;
  throw SecurityError(identity, "no such identity (allowed: " + all + ")");
}

std::string subject_of(const std::string& identity) { return "CN=ptsurg_" + identity; }

void init_keystore(const fs::path& dir, const InitOptions& o) {
  if (o.validity_days < 1 || o.validity_days > 36500)
    throw SecurityError(dir.string(), fmt::format("--days must be in [1, 36500] (got {})", o.validity_days));
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec))
    throw SecurityError(dir.string(), "exists and is not empty (a keystore is never overwritten)");
  const Layout l{dir};
  try {
    fs::create_directories(dir / "public");
    fs::create_directories(dir / "private");
    fs::permissions(dir / "private", fs::perms::owner_all, fs::perm_options::replace);
    const auto nb = -std::chrono::seconds(3600);  // an hour of clock skew between hosts
    const auto na = days(o.validity_days);

    Ptr<EVP_PKEY> id_key = new_key();
    Ptr<X509> id_ca = make_cert(id_key.get(), "CN=ptsurg identity CA,O=ptsurg", nullptr, id_key.get(), true, nb, na);
    Ptr<EVP_PKEY> perm_key = new_key();
    Ptr<X509> perm_ca =
        make_cert(perm_key.get(), "CN=ptsurg permissions CA,O=ptsurg", nullptr, perm_key.get(), true, nb, na);
    write_file(l.identity_ca(), cert_pem(id_ca.get()), 0644);
    write_file(l.permissions_ca(), cert_pem(perm_ca.get()), 0644);
    write_file(l.identity_ca_key(), key_pem(id_key.get()), 0600);
    write_file(l.permissions_ca_key(), key_pem(perm_key.get()), 0600);

    const std::string gov = governance_xml();
    write_file(l.governance_xml(), gov, 0644);
    write_file(l.governance(), smime_sign(perm_ca.get(), perm_key.get(), gov), 0644);

    const auto now = std::chrono::system_clock::now();
    for (const auto& g : grants()) {
      const fs::path e = l.enclave(g.identity);
      fs::create_directories(e);
      fs::permissions(e, fs::perms::owner_all, fs::perm_options::replace);
      Ptr<EVP_PKEY> key = new_key();
      Ptr<X509> cert = make_cert(key.get(), subject_of(g.identity), id_ca.get(), id_key.get(), false, nb, na);
      write_file(e / "key.pem", key_pem(key.get()), 0600);
      write_file(e / "cert.pem", cert_pem(cert.get()), 0644);
      const std::string perm = permissions_xml(g, now + nb, now + na);
      write_file(e / "permissions.xml", perm, 0644);
      write_file(e / "permissions.p7s", smime_sign(perm_ca.get(), perm_key.get(), perm), 0644);
    }
  } catch (...) {
    fs::remove_all(dir, ec);
    throw;
  }
}

std::vector<std::pair<std::string, std::string>> Credentials::properties() const {
  auto uri = [](const fs::path& p) { return "file://" + fs::absolute(p).lexically_normal().string(); };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

Credentials load_credentials(const fs::path& dir, const std::string& identity) {
  (void)grant_of(identity);
  if (!fs::is_directory(dir)) throw SecurityError(dir.string(), "not a keystore directory (run `ptsurg security init DIR`)");
  const Layout l{dir};
  Credentials c;
  c.identity = identity;
  c.identity_ca = l.identity_ca();
  c.permissions_ca = l.permissions_ca();
  c.governance = l.governance();
  c.certificate = l.enclave(identity) / "cert.pem";
  c.private_key = l.enclave(identity) / "key.pem";
  c.permissions = l.enclave(identity) / "permissions.p7s";

  Ptr<X509> id_ca = load_cert(c.identity_ca);
  Ptr<X509> cert = load_cert(c.certificate);
  verify_chain(cert.get(), c.certificate, id_ca.get(), c.identity_ca);
  check_private_mode(c.private_key);
  Ptr<EVP_PKEY> key = load_key(c.private_key);
  if (X509_check_private_key(cert.get(), key.get()) != 1)
    throw SecurityError(c.private_key.string(), "is not the key of " + c.certificate.string());

  Ptr<X509> perm_ca = load_cert(c.permissions_ca);
  (void)smime_verify(c.governance, perm_ca.get(), c.permissions_ca);
  const std::string perm = smime_verify(c.permissions, perm_ca.get(), c.permissions_ca);
  const std::string subject = subject_of(identity);
  if (element(perm, "subject_name").value_or("") != subject)
    throw SecurityError(c.permissions.string(), fmt::format("grants '{}', not this identity's '{}'",
                                                            element(perm, "subject_name").value_or("nobody"), subject));
  const auto nb = parse_xml_time(element(perm, "not_before").value_or(""));
  const auto na = parse_xml_time(element(perm, "not_after").value_or(""));
  if (!nb || !na) throw SecurityError(c.permissions.string(), "no valid <validity> (not_before, not_after)");
  const auto now = std::chrono::system_clock::now();
  if (now < *nb) throw SecurityError(c.permissions.string(), "not valid yet (not_before " + xml_time(*nb) + ")");
  if (now > *na) throw SecurityError(c.permissions.string(), "expired (not_after " + xml_time(*na) + ")");
  return c;
}

std::vector<std::string> check_keystore(const fs::path& dir) {
  std::vector<std::string> lines;
  for (const auto& id : identity_names()) {
    const Credentials c = load_credentials(dir, id);
    const Grant& g = grant_of(id);
    lines.push_back(fmt::format("{}: ok ({}; publishes {} topic(s), subscribes {})", id, subject_of(id),
                                g.publish.size(), g.subscribe.size()));
  }
  return lines;
}

void reissue_certificate(const fs::path& dir, const std::string& identity, std::chrono::seconds not_before,
                         std::chrono::seconds not_after) {
  (void)grant_of(identity);
  const Layout l{dir};
  Ptr<X509> ca = load_cert(l.identity_ca());
  Ptr<EVP_PKEY> ca_key = load_key(l.identity_ca_key());
  Ptr<EVP_PKEY> key = load_key(l.enclave(identity) / "key.pem");
  Ptr<X509> cert = make_cert(key.get(), subject_of(identity), ca.get(), ca_key.get(), false, not_before, not_after);
  write_file(l.enclave(identity) / "cert.pem", cert_pem(cert.get()), 0644);
}

std::string sign_document(const fs::path& dir, const std::string& text) {
  const Layout l{dir};
  Ptr<X509> ca = load_cert(l.permissions_ca());
  Ptr<EVP_PKEY> key = load_key(l.permissions_ca_key());
  return smime_sign(ca.get(), key.get(), text);
}

std::optional<SecurityChoice> resolve_choice(const std::string& flag_value) {
  std::string value = flag_value;
  std::string source = "--security";
  if (value.empty()) {
    const char* env = std::getenv("PTSURG_SECURITY");
    if (env == nullptr || *env == '\0') return std::nullopt;
    value = env;
    source = "PTSURG_SECURITY";
  }
  SecurityChoice c;
  c.source = source;
  if (value == "off") {
    c.off = true;
  } else {
    c.dir = value;
  }
  return c;
}

std::string no_choice_message() {
  return "no security choice: give --security DIR (a keystore made by `ptsurg security init DIR`) or "
         "--security off, or set PTSURG_SECURITY";
}

}  // namespace ptsurg::security
