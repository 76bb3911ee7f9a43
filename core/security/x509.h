// The few OpenSSL operations DDS Security material needs: P-256 keys, a CA,
// certificates it issues, S/MIME signatures of XML documents, and the checks
// that read them back. Everything is PEM text in and out.
//
//   Pem ca = MakeCertificateAuthority("CN=pse CA,O=pse", days);
//   Pem leaf = IssueCertificate(ca, "CN=pse-actor,O=pse", {now, now + days});
//   std::string signed_doc = SmimeSign(ca, "<dds>…</dds>");
//
// Failures throw pse::Error naming the operation and OpenSSL's reason.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace pse::security {

using TimePoint = std::chrono::system_clock::time_point;

// A certificate and its private key, both PEM.
struct Pem {
  std::string certificate;
  std::string private_key;
};

struct Validity {
  TimePoint not_before;
  TimePoint not_after;
};

// A self-signed CA certificate (may sign certificates and S/MIME documents).
// `subject` is "CN=…,O=…" (comma-separated key=value pairs).
Pem MakeCertificateAuthority(const std::string& subject, const Validity& validity);

// A leaf identity certificate for `subject`, signed by `ca`, with a fresh key.
Pem IssueCertificate(const Pem& ca, const std::string& subject, const Validity& validity);

// `document` signed by `ca` as S/MIME multipart/signed text (detached,
// text mode), the form DDS Security's governance and permissions files take.
std::string SmimeSign(const Pem& ca, const std::string& document);

// Checks, each returning "" when good or the reason it is not:
// `certificate` parses, is inside its validity at `now`, and chains to `ca`.
std::string CertificateProblem(const std::string& certificate, const std::string& ca, TimePoint now);
// `private_key` parses and belongs to `certificate`.
std::string KeyProblem(const std::string& private_key, const std::string& certificate);
// `smime` parses and its signature verifies against `ca`.
std::string SignatureProblem(const std::string& smime, const std::string& ca);

// The certificate's subject as "CN=…,O=…", for permissions documents and logs.
std::string SubjectOf(const std::string& certificate);
// The certificate's serial number in hex ("" if it does not parse).
std::string SerialOf(const std::string& certificate);

// A certificate revocation list signed by `ca` naming `revoked` (PEM
// certificates), issued at validity.not_before and due for renewal at
// validity.not_after (after that, peers that check it refuse everyone).
std::string MakeRevocationList(const Pem& ca, const std::vector<std::string>& revoked, const Validity& validity);
// `crl` parses and verifies against `ca`, and does not list `certificate`;
// else the reason ("revoked (serial …)", …).
std::string RevocationProblem(const std::string& certificate, const std::string& crl, const std::string& ca);

}  // namespace pse::security
