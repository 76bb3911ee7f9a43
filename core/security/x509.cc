#include "core/security/x509.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <ctime>
#include <memory>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace pse::security {
namespace {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using CertPtr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using NamePtr = std::unique_ptr<X509_NAME, Deleter<X509_NAME, X509_NAME_free>>;
using CrlPtr = std::unique_ptr<X509_CRL, Deleter<X509_CRL, X509_CRL_free>>;

// OpenSSL's queued reasons, newest last, then cleared.
std::string OpenSslReason() {
  std::string reason;
  for (unsigned long code = ERR_get_error(); code != 0; code = ERR_get_error()) {
    char text[256];
    ERR_error_string_n(code, text, sizeof(text));
    if (!reason.empty()) reason += "; ";
    reason += text;
  }
  return reason.empty() ? "unknown OpenSSL error" : reason;
}

[[noreturn]] void Fail(const std::string& what) {
  throw Error("security: " + what + ": " + OpenSslReason());
}

BioPtr ReadBio(const std::string& text) {
  return BioPtr(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

std::string Drain(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<size_t>(size));
}

CertPtr ParseCertificate(const std::string& pem) {
  BioPtr bio = ReadBio(pem);
  return CertPtr(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
}

KeyPtr ParseKey(const std::string& pem) {
  BioPtr bio = ReadBio(pem);
  return KeyPtr(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
}

KeyPtr NewKey() {
  KeyPtr key(EVP_EC_gen("P-256"));
  if (!key) Fail("cannot make a P-256 key");
  return key;
}

// "CN=a,O=b" -> an X509_NAME with those entries, in that order.
NamePtr ParseName(const std::string& subject) {
  NamePtr name(X509_NAME_new());
  std::istringstream parts(subject);
  for (std::string part; std::getline(parts, part, ',');) {
    const size_t eq = part.find('=');
    if (eq == std::string::npos) throw Error("security: subject '" + subject + "' is not key=value,…");
    const std::string key = part.substr(0, eq), value = part.substr(eq + 1);
    if (!X509_NAME_add_entry_by_txt(name.get(), key.c_str(), MBSTRING_UTF8,
                                    reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1, 0)) {
      Fail("bad subject entry '" + part + "'");
    }
  }
  return name;
}

void SetValidity(X509* cert, const Validity& validity) {
  const time_t from = std::chrono::system_clock::to_time_t(validity.not_before);
  const time_t to = std::chrono::system_clock::to_time_t(validity.not_after);
  if (!ASN1_TIME_set(X509_getm_notBefore(cert), from) || !ASN1_TIME_set(X509_getm_notAfter(cert), to)) {
    Fail("cannot set the certificate's validity");
  }
}

void AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr || !X509_add_ext(cert, ext, -1)) Fail(std::string("cannot add extension ") + value);
  X509_EXTENSION_free(ext);
}

void SetRandomSerial(X509* cert) {
  unsigned char bytes[16];
  if (RAND_bytes(bytes, sizeof(bytes)) != 1) Fail("no random bytes for a serial number");
  bytes[0] &= 0x7f;  // Positive.
  BIGNUM* bn = BN_bin2bn(bytes, sizeof(bytes), nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert));
  BN_free(bn);
}

// A certificate for `key` with `subject`, signed by issuer (or itself).
CertPtr BuildCertificate(EVP_PKEY* key, const std::string& subject, const Validity& validity,
                         X509* issuer, EVP_PKEY* issuer_key, bool is_ca) {
  CertPtr cert(X509_new());
  X509_set_version(cert.get(), 2);
  SetRandomSerial(cert.get());
  SetValidity(cert.get(), validity);
  NamePtr name = ParseName(subject);
  X509_set_subject_name(cert.get(), name.get());
  X509_set_issuer_name(cert.get(), issuer ? X509_get_subject_name(issuer) : name.get());
  X509_set_pubkey(cert.get(), key);
  X509* signer_cert = issuer ? issuer : cert.get();
  if (is_ca) {
    AddExtension(cert.get(), signer_cert, NID_basic_constraints, "critical,CA:TRUE");
    AddExtension(cert.get(), signer_cert, NID_key_usage, "critical,digitalSignature,keyCertSign,cRLSign");
  } else {
    AddExtension(cert.get(), signer_cert, NID_basic_constraints, "critical,CA:FALSE");
    AddExtension(cert.get(), signer_cert, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  AddExtension(cert.get(), signer_cert, NID_subject_key_identifier, "hash");
  if (!X509_sign(cert.get(), issuer_key ? issuer_key : key, EVP_sha256())) Fail("cannot sign the certificate");
  return cert;
}

Pem ToPem(X509* cert, EVP_PKEY* key) {
  BioPtr cert_out(BIO_new(BIO_s_mem())), key_out(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509(cert_out.get(), cert) ||
      !PEM_write_bio_PrivateKey(key_out.get(), key, nullptr, nullptr, 0, nullptr, nullptr)) {
    Fail("cannot write PEM");
  }
  return Pem{Drain(cert_out.get()), Drain(key_out.get())};
}

StorePtr StoreWith(X509* ca) {
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

}  // namespace

Pem MakeCertificateAuthority(const std::string& subject, const Validity& validity) {
  KeyPtr key = NewKey();
  CertPtr cert = BuildCertificate(key.get(), subject, validity, nullptr, nullptr, /*is_ca=*/true);
  return ToPem(cert.get(), key.get());
}

Pem IssueCertificate(const Pem& ca, const std::string& subject, const Validity& validity) {
  CertPtr ca_cert = ParseCertificate(ca.certificate);
  KeyPtr ca_key = ParseKey(ca.private_key);
  if (!ca_cert || !ca_key) Fail("cannot read the CA certificate or key");
  KeyPtr key = NewKey();
  CertPtr cert = BuildCertificate(key.get(), subject, validity, ca_cert.get(), ca_key.get(), false);
  return ToPem(cert.get(), key.get());
}

std::string SmimeSign(const Pem& ca, const std::string& document) {
  CertPtr ca_cert = ParseCertificate(ca.certificate);
  KeyPtr ca_key = ParseKey(ca.private_key);
  if (!ca_cert || !ca_key) Fail("cannot read the CA certificate or key");
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  BioPtr in = ReadBio(document);
  Pkcs7Ptr p7(PKCS7_sign(ca_cert.get(), ca_key.get(), nullptr, in.get(), flags));
  if (!p7) Fail("cannot sign the document");
  BioPtr out(BIO_new(BIO_s_mem()));
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags)) Fail("cannot write the S/MIME document");
  return Drain(out.get());
}

std::string CertificateProblem(const std::string& certificate, const std::string& ca, TimePoint now) {
  CertPtr cert = ParseCertificate(certificate);
  if (!cert) return "not a PEM certificate (" + OpenSslReason() + ")";
  CertPtr ca_cert = ParseCertificate(ca);
  if (!ca_cert) return "the CA file is not a PEM certificate (" + OpenSslReason() + ")";
  const time_t at = std::chrono::system_clock::to_time_t(now);
  if (X509_cmp_time(X509_get0_notAfter(cert.get()), const_cast<time_t*>(&at)) < 0) {
    return "certificate expired (not after " + [&] {
      BioPtr out(BIO_new(BIO_s_mem()));
      ASN1_TIME_print(out.get(), X509_get0_notAfter(cert.get()));
      return Drain(out.get());
    }() + ")";
  }
  if (X509_cmp_time(X509_get0_notBefore(cert.get()), const_cast<time_t*>(&at)) > 0) {
    return "certificate not yet valid";
  }
  StorePtr store = StoreWith(ca_cert.get());
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
  X509_STORE_CTX_set_time(ctx.get(), 0, at);
  if (X509_verify_cert(ctx.get()) != 1) {
    return std::string("does not chain to the CA: ") +
           X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
  }
  return "";
}

std::string KeyProblem(const std::string& private_key, const std::string& certificate) {
  KeyPtr key = ParseKey(private_key);
  if (!key) return "not a PEM private key (" + OpenSslReason() + ")";
  CertPtr cert = ParseCertificate(certificate);
  if (!cert) return "the certificate is not PEM";
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    return "the key does not belong to the certificate";
  }
  return "";
}

std::string SignatureProblem(const std::string& smime, const std::string& ca) {
  CertPtr ca_cert = ParseCertificate(ca);
  if (!ca_cert) return "the CA file is not a PEM certificate (" + OpenSslReason() + ")";
  BioPtr in = ReadBio(smime);
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content));
  BioPtr content_owner(content);
  if (!p7) return "not an S/MIME signed document (" + OpenSslReason() + ")";
  StorePtr store = StoreWith(ca_cert.get());
  X509_STORE_set_purpose(store.get(), X509_PURPOSE_ANY);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    return "signature does not verify against the permissions CA (" + OpenSslReason() + ")";
  }
  return "";
}

std::string SubjectOf(const std::string& certificate) {
  CertPtr cert = ParseCertificate(certificate);
  if (!cert) return "";
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert.get()), 0, XN_FLAG_RFC2253);
  return Drain(out.get());
}

std::string SerialOf(const std::string& certificate) {
  CertPtr cert = ParseCertificate(certificate);
  if (!cert) return "";
  BIGNUM* bn = ASN1_INTEGER_to_BN(X509_get0_serialNumber(cert.get()), nullptr);
  char* hex = BN_bn2hex(bn);
  std::string serial = hex != nullptr ? hex : "";
  OPENSSL_free(hex);
  BN_free(bn);
  return serial;
}

std::string MakeRevocationList(const Pem& ca, const std::vector<std::string>& revoked, const Validity& validity) {
  CertPtr ca_cert = ParseCertificate(ca.certificate);
  KeyPtr ca_key = ParseKey(ca.private_key);
  if (!ca_cert || !ca_key) Fail("cannot read the CA certificate or key");
  CrlPtr crl(X509_CRL_new());
  X509_CRL_set_version(crl.get(), 1);  // v2
  X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca_cert.get()));
  using AsnTimePtr = std::unique_ptr<ASN1_TIME, Deleter<ASN1_TIME, ASN1_TIME_free>>;
  AsnTimePtr last(ASN1_TIME_set(nullptr, std::chrono::system_clock::to_time_t(validity.not_before)));
  AsnTimePtr next(ASN1_TIME_set(nullptr, std::chrono::system_clock::to_time_t(validity.not_after)));
  if (!last || !next || !X509_CRL_set1_lastUpdate(crl.get(), last.get()) || !X509_CRL_set1_nextUpdate(crl.get(), next.get())) {
    Fail("cannot set the revocation list's dates");
  }
  for (const std::string& pem : revoked) {
    CertPtr cert = ParseCertificate(pem);
    if (!cert) Fail("a certificate to revoke does not parse");
    X509_REVOKED* entry = X509_REVOKED_new();
    if (entry == nullptr || !X509_REVOKED_set_serialNumber(entry, X509_get_serialNumber(cert.get())) ||
        !X509_REVOKED_set_revocationDate(entry, last.get()) || !X509_CRL_add0_revoked(crl.get(), entry)) {
      X509_REVOKED_free(entry);
      Fail("cannot add a certificate to the revocation list");
    }
  }
  X509_CRL_sort(crl.get());
  if (!X509_CRL_sign(crl.get(), ca_key.get(), EVP_sha256())) Fail("cannot sign the revocation list");
  BioPtr out(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509_CRL(out.get(), crl.get())) Fail("cannot write the revocation list");
  return Drain(out.get());
}

std::string RevocationProblem(const std::string& certificate, const std::string& crl_pem, const std::string& ca) {
  BioPtr in = ReadBio(crl_pem);
  CrlPtr crl(PEM_read_bio_X509_CRL(in.get(), nullptr, nullptr, nullptr));
  if (!crl) return "the revocation list is not a PEM CRL (" + OpenSslReason() + ")";
  CertPtr ca_cert = ParseCertificate(ca);
  if (!ca_cert) return "the CA file is not a PEM certificate (" + OpenSslReason() + ")";
  KeyPtr ca_public(X509_get_pubkey(ca_cert.get()));
  if (!ca_public || X509_CRL_verify(crl.get(), ca_public.get()) != 1) {
    ERR_clear_error();
    return "the revocation list is not signed by the identity CA";
  }
  const time_t now = std::time(nullptr);
  if (X509_CRL_get0_nextUpdate(crl.get()) != nullptr &&
      X509_cmp_time(X509_CRL_get0_nextUpdate(crl.get()), const_cast<time_t*>(&now)) < 0) {
    return "the revocation list is past its next update (peers that check it refuse everyone): make it again";
  }
  CertPtr cert = ParseCertificate(certificate);
  if (!cert) return "not a PEM certificate";
  X509_REVOKED* entry = nullptr;
  if (X509_CRL_get0_by_cert(crl.get(), &entry, cert.get()) == 1) return "revoked (serial " + SerialOf(certificate) + ")";
  return "";
}

}  // namespace pse::security
