// The keystore of `ptsurg security init` (security/keystore.hpp): what it makes, and
// every file that load_credentials must refuse, each named in the error.
#include "security/keystore.hpp"

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using ptsurg::security::SecurityError;
namespace sec = ptsurg::security;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "ptsurg-keystore-test-XXXXXX").string();
    REQUIRE(::mkdtemp(t.data()) != nullptr);
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::trunc);
  out << text;
}

unsigned mode_of(const fs::path& p) {
  struct stat st {};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  return st.st_mode & 0777;
}

/// The SecurityError of `f`, which must throw one.
template <class F>
SecurityError refused(F&& f) {
  try {
    f();
  } catch (const SecurityError& e) {
    return e;
  }
  FAIL("no SecurityError");
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("security init makes a keystore every identity of which validates", "[security]") {
  TempDir t;
  const fs::path ks = t.path / "ks";
  sec::init_keystore(ks);
  const auto lines = sec::check_keystore(ks);
  REQUIRE(lines.size() == 7);
  for (const char* id : {"plant", "estimator", "controller", "supervisor", "launcher", "console", "drill"}) {
    const auto c = sec::load_credentials(ks, id);
    CHECK(mode_of(c.private_key) == 0600);
    CHECK(fs::exists(c.permissions));
    bool has_key_property = false;
    for (const auto& [k, v] : c.properties())
      if (k == "dds.sec.auth.builtin.PKI-DH.private_key") has_key_property = v == "file://" + fs::absolute(c.private_key).string();
    CHECK(has_key_property);
  }
  CHECK(mode_of(ks / "private" / "identity_ca.key.pem") == 0600);
  CHECK(mode_of(ks / "private" / "permissions_ca.key.pem") == 0600);
  CHECK(mode_of(ks / "private") == 0700);
  // A keystore is never overwritten.
  CHECK_THROWS_AS(sec::init_keystore(ks), SecurityError);
}

TEST_CASE("each permissions document grants exactly its identity's topics", "[security]") {
  TempDir t;
  const fs::path ks = t.path / "ks";
  sec::init_keystore(ks);
  // Who may publish the commanding topics: one identity each (issue 11).
  const std::vector<std::pair<std::string, std::string>> only = {
      {"ptsurg/actuator_command", "controller"}, {"ptsurg/safety_command", "supervisor"},
      {"ptsurg/alarm", "supervisor"},            {"ptsurg/alarm_ack", "console"},
      {"ptsurg/fault_command", "drill"},         {"ptsurg/joint_measurement", "plant"},
      {"ptsurg/ground_truth", "plant"}};
  for (const auto& id : sec::identity_names()) {
    const std::string xml = slurp(ks / "enclaves" / id / "permissions.xml");
    CHECK(xml.find("<subject_name>CN=ptsurg_" + id + "</subject_name>") != std::string::npos);
    CHECK(xml.find("<default>DENY</default>") != std::string::npos);
    const auto pub_from = xml.find("<publish>");
    const auto pub_to = xml.find("</publish>");
    REQUIRE(pub_from != std::string::npos);
    const std::string publish = xml.substr(pub_from, pub_to - pub_from);
    for (const auto& [topic, owner] : only) {
      INFO(id << " / " << topic);
      CHECK((publish.find("<topic>" + topic + "</topic>") != std::string::npos) == (id == owner));
    }
  }
  const std::string gov = slurp(ks / "governance.xml");
  CHECK(gov.find("<allow_unauthenticated_participants>false</allow_unauthenticated_participants>") != std::string::npos);
  CHECK(gov.find("<discovery_protection_kind>ENCRYPT</discovery_protection_kind>") != std::string::npos);
  CHECK(gov.find("<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>") != std::string::npos);
  CHECK(gov.find("<rtps_protection_kind>SIGN</rtps_protection_kind>") != std::string::npos);
}

TEST_CASE("a tampered, foreign or misplaced keystore file is refused naming it", "[security]") {
  TempDir t;
  const fs::path ks = t.path / "ks";
  sec::init_keystore(ks);
  const fs::path console = ks / "enclaves" / "console";

  SECTION("a permissions document edited after signing") {
    const fs::path p = console / "permissions.p7s";
    std::string doc = slurp(p);
    const auto at = doc.find("<topic>ptsurg/alarm_ack</topic>");
    REQUIRE(at != std::string::npos);
    doc.replace(at, std::string("<topic>ptsurg/alarm_ack</topic>").size(), "<topic>ptsurg/actuator_command</topic>");
    spit(p, doc);
    const auto e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(e.file() == p.string());
    CHECK(std::string(e.what()).find("signature does not verify") != std::string::npos);
    // The other identities are still fine.
    CHECK_NOTHROW(sec::load_credentials(ks, "controller"));
  }
  SECTION("a governance document edited after signing") {
    const fs::path p = ks / "governance.p7s";
    std::string doc = slurp(p);
    const auto at = doc.find("<allow_unauthenticated_participants>false");
    REQUIRE(at != std::string::npos);
    doc.replace(at, std::string("<allow_unauthenticated_participants>false").size(),
                "<allow_unauthenticated_participants>true");
    spit(p, doc);
    CHECK(refused([&] { sec::load_credentials(ks, "plant"); }).file() == p.string());
  }
  SECTION("another identity's (validly signed) permissions") {
    fs::copy_file(ks / "enclaves" / "controller" / "permissions.p7s", console / "permissions.p7s",
                  fs::copy_options::overwrite_existing);
    const auto e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(e.file() == (console / "permissions.p7s").string());
    CHECK(std::string(e.what()).find("CN=ptsurg_controller") != std::string::npos);
  }
  SECTION("an identity and permissions signed by another keystore's CAs") {
    const fs::path other = t.path / "other";
    sec::init_keystore(other);
    fs::copy_file(other / "enclaves" / "console" / "cert.pem", console / "cert.pem", fs::copy_options::overwrite_existing);
    const auto e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(e.file() == (console / "cert.pem").string());
    fs::copy_file(ks / "enclaves" / "plant" / "cert.pem", console / "cert.pem", fs::copy_options::overwrite_existing);
    // A certificate of this CA, but not for this key.
    CHECK(refused([&] { sec::load_credentials(ks, "console"); }).file() == (console / "key.pem").string());
    sec::init_keystore(t.path / "third");
    fs::copy_file(t.path / "third" / "enclaves" / "plant" / "permissions.p7s", ks / "enclaves" / "plant" / "permissions.p7s",
                  fs::copy_options::overwrite_existing);
    CHECK(refused([&] { sec::load_credentials(ks, "plant"); }).file() ==
          (ks / "enclaves" / "plant" / "permissions.p7s").string());
  }
  SECTION("an expired certificate, and one not valid yet") {
    sec::reissue_certificate(ks, "console", -std::chrono::hours(48), -std::chrono::hours(24));
    auto e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(e.file() == (console / "cert.pem").string());
    CHECK(std::string(e.what()).find("expired") != std::string::npos);
    sec::reissue_certificate(ks, "console", std::chrono::hours(24), std::chrono::hours(48));
    e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(std::string(e.what()).find("not yet valid") != std::string::npos);
    sec::reissue_certificate(ks, "console", -std::chrono::hours(1), std::chrono::hours(24));
    CHECK_NOTHROW(sec::load_credentials(ks, "console"));
  }
  SECTION("expired permissions, validly signed") {
    std::string xml = slurp(console / "permissions.xml");
    const auto a = xml.find("<not_after>") + std::string("<not_after>").size();
    xml.replace(a, 19, "2020-01-01T00:00:00");
    spit(console / "permissions.p7s", sec::sign_document(ks, xml));
    const auto e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(e.file() == (console / "permissions.p7s").string());
    CHECK(std::string(e.what()).find("expired") != std::string::npos);
  }
  SECTION("a private key readable by others, a missing file, an unknown identity") {
    fs::permissions(console / "key.pem", fs::perms::others_read, fs::perm_options::add);
    auto e = refused([&] { sec::load_credentials(ks, "console"); });
    CHECK(e.file() == (console / "key.pem").string());
    CHECK(std::string(e.what()).find("chmod 600") != std::string::npos);
    fs::remove(ks / "public" / "permissions_ca.cert.pem");
    CHECK(refused([&] { sec::load_credentials(ks, "plant"); }).file() ==
          (ks / "public" / "permissions_ca.cert.pem").string());
    CHECK_THROWS_AS(sec::load_credentials(ks, "intruder"), SecurityError);
    CHECK_THROWS_AS(sec::load_credentials(t.path / "nowhere", "plant"), SecurityError);
  }
}

TEST_CASE("the security choice comes from --security, else PTSURG_SECURITY", "[security]") {
  ::unsetenv("PTSURG_SECURITY");
  CHECK_FALSE(sec::resolve_choice("").has_value());
  CHECK(sec::resolve_choice("off")->off);
  CHECK(sec::resolve_choice("/k")->dir == fs::path("/k"));
  ::setenv("PTSURG_SECURITY", "/env/ks", 1);
  CHECK(sec::resolve_choice("")->dir == fs::path("/env/ks"));
  CHECK(sec::resolve_choice("")->source == "PTSURG_SECURITY");
  CHECK(sec::resolve_choice("off")->off);  // the flag wins
  ::unsetenv("PTSURG_SECURITY");
}
