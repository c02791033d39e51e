#pragma once
// The DDS-Security keystore of ptsurg (docs/security.md): two certificate
// authorities, one identity per service and operator tool, a signed governance
// document and one signed, least-privilege permissions document per identity.
//
//   DIR/public/identity_ca.cert.pem       signs the identities (DDS:Auth:PKI-DH)
//   DIR/public/permissions_ca.cert.pem    signs governance and permissions (DDS:Access:Permissions)
//   DIR/private/{identity,permissions}_ca.key.pem   the CAs' keys (0600; keep offline in production)
//   DIR/governance.xml, DIR/governance.p7s          the domain rule (text, and S/MIME signed)
//   DIR/enclaves/NAME/cert.pem, key.pem (0600), permissions.xml, permissions.p7s
//
// Every key is ECDSA P-256 and every signature ecdsa-with-SHA256 (what Fast DDS
// 2.9's builtin plugins accept). No DDS here: libcrypto only.

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ptsurg::security {

/// A keystore file is missing, unreadable, expired, wrongly signed or tampered.
/// what() is "FILE: reason"; file() names it.
class SecurityError : public std::runtime_error {
 public:
  SecurityError(std::string file, const std::string& reason)
      : std::runtime_error(file + ": " + reason), file_(std::move(file)) {}
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

/// What one identity may publish and subscribe (topic names or fnmatch patterns).
struct Grant {
  std::string identity;
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};

/// The least-privilege table (issue 11): plant, estimator, controller, supervisor,
/// launcher (the recorder of `ptsurg run`), console, drill.
const std::vector<Grant>& grants();
/// grants()' identities, in order.
std::vector<std::string> identity_names();
/// The grant of `identity`; SecurityError if there is none.
const Grant& grant_of(const std::string& identity);

/// The certificate subject of an identity ("CN=ptsurg_plant").
std::string subject_of(const std::string& identity);

struct InitOptions {
  int validity_days = 365;  ///< of the CAs, identities and permissions
};

/// Creates a keystore in `dir`, which must not exist or be empty. SecurityError naming
/// the file on any failure (nothing half-made is left behind).
void init_keystore(const std::filesystem::path& dir, const InitOptions& o = {});

/// The files one participant needs, validated.
struct Credentials {
  std::string identity;
  std::filesystem::path identity_ca, certificate, private_key, permissions_ca, governance, permissions;
  /// The DomainParticipant properties (dds.sec.*) that load these files.
  std::vector<std::pair<std::string, std::string>> properties() const;
};

/// Validates `identity`'s files in keystore `dir` and returns them: each exists and
/// parses; the certificate chains to the identity CA and is within its validity; the key
/// is the certificate's and readable by its owner only; governance and permissions verify
/// against the permissions CA, and the permissions grant this certificate's subject and
/// are within their validity. SecurityError naming the first bad file.
Credentials load_credentials(const std::filesystem::path& dir, const std::string& identity);

/// load_credentials for every identity of grants(); returns one line per identity.
std::vector<std::string> check_keystore(const std::filesystem::path& dir);

/// Re-issues `identity`'s certificate (same key) from the keystore's identity CA with
/// the validity [now + not_before, now + not_after] — rotation, and expired
/// certificates for tests.
void reissue_certificate(const std::filesystem::path& dir, const std::string& identity,
                         std::chrono::seconds not_before, std::chrono::seconds not_after);

/// Signs `text` as S/MIME (detached, text/plain) with the keystore's permissions CA.
std::string sign_document(const std::filesystem::path& dir, const std::string& text);

// ------------------------------------------------------------ the user's choice

/// --security DIR|off, else $PTSURG_SECURITY.
struct SecurityChoice {
  bool off = false;
  std::filesystem::path dir;  ///< when !off
  std::string source;         ///< "--security" or "PTSURG_SECURITY"
};

/// The choice from a --security value (empty: not given) or, failing that, the
/// environment; nullopt when neither says anything.
std::optional<SecurityChoice> resolve_choice(const std::string& flag_value);

/// What a command says when neither --security nor PTSURG_SECURITY is given.
std::string no_choice_message();

}  // namespace ptsurg::security
