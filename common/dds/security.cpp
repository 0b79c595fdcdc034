// SPDX-License-Identifier: Apache-2.0
#include "dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>

#include <ctime>
#include <memory>
#include <regex>

#ifndef SHOAL_DDS_SECURITY_DIR
#define SHOAL_DDS_SECURITY_DIR ""
#endif

namespace shoal::dds {
namespace {

using Clock = std::chrono::system_clock;

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const noexcept { Free(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

/// OpenSSL's queued errors as one line (and the queue cleared).
std::string OpensslErrors() {
  std::string text;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!text.empty()) text += "; ";
    text += buf;
  }
  return text.empty() ? "no detail" : text;
}

[[noreturn]] void Fail(const std::filesystem::path& file, const std::string& why) {
  ERR_clear_error();
  throw SecurityError(file.string() + ": " + why);
}

BioPtr OpenFile(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) Fail(file, "missing (not a regular file)");
  BioPtr bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) Fail(file, "cannot be read (" + OpensslErrors() + ")");
  return bio;
}

X509Ptr ReadCertificate(const std::filesystem::path& file) {
  BioPtr bio = OpenFile(file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail(file, "not a PEM certificate (" + OpensslErrors() + ")");
  return cert;
}

StorePtr StoreOf(const std::filesystem::path& ca_file) {
  X509Ptr ca = ReadCertificate(ca_file);
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) {
    Fail(ca_file, "cannot be used as a CA (" + OpensslErrors() + ")");
  }
  return store;
}

Clock::time_point TimeOf(const ASN1_TIME* t) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return Clock::time_point::min();
  return Clock::from_time_t(timegm(&tm));
}

std::string Iso(Clock::time_point t) {
  const std::time_t s = Clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

/// Verifies an S/MIME document against `store`; returns its signed text.
std::string VerifiedText(const std::filesystem::path& file, X509_STORE* store,
                         const std::filesystem::path& ca_file) {
  BioPtr bio = OpenFile(file);
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content));
  BioPtr content_owner(content);
  if (!p7) Fail(file, "not an S/MIME signed document (" + OpensslErrors() + ")");
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store, content, out.get(), PKCS7_TEXT) != 1) {
    Fail(file, "signature does not verify against " + ca_file.string() +
                   " (tampered, or "
                   "signed by another CA: " +
                   OpensslErrors() + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// The grant's <not_after> (UTC) in a permissions document.
Clock::time_point GrantEnd(const std::string& xml, const std::filesystem::path& file) {
  static const std::regex re(
      R"(<not_after>\s*(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2})[^<]*</not_after>)");
  std::smatch m;
  if (!std::regex_search(xml, m, re)) Fail(file, "no <validity><not_after> in the grant");
  std::tm tm{};
  tm.tm_year = std::stoi(m[1]) - 1900;
  tm.tm_mon = std::stoi(m[2]) - 1;
  tm.tm_mday = std::stoi(m[3]);
  tm.tm_hour = std::stoi(m[4]);
  tm.tm_min = std::stoi(m[5]);
  tm.tm_sec = std::stoi(m[6]);
  return Clock::from_time_t(timegm(&tm));
}

std::string Plugin(const char* name) {
  const std::string dir = SHOAL_DDS_SECURITY_DIR;
  return dir.empty() ? name : dir + "/lib" + name + ".so";
}

std::string FileUri(const std::filesystem::path& p) {
  return "file:" + std::filesystem::absolute(p).lexically_normal().string();
}

}  // namespace

SecurityFiles KeystoreFiles(const std::filesystem::path& keystore, std::string_view name) {
  const std::filesystem::path own = keystore / std::string(name);
  return SecurityFiles{keystore / "identity_ca.pem",
                       own / "cert.pem",
                       own / "key.pem",
                       keystore / "permissions_ca.pem",
                       keystore / "governance.p7s",
                       own / "permissions.p7s"};
}

SecurityCheck CheckSecurity(const SecurityFiles& f, std::chrono::seconds margin) {
  const Clock::time_point now = Clock::now();
  const Clock::time_point limit = now + margin;
  const auto margin_text = std::to_string(margin.count()) + " s";

  // The key: present, a key, and private to its owner.
  std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>> key;
  {
    BioPtr bio = OpenFile(f.private_key);
    struct stat st {};
    if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%03o", st.st_mode & 0777);
      Fail(f.private_key,
           std::string("readable by group or others (mode ") + mode + "); chmod 600 it");
    }
    // Never a pass-phrase prompt: an encrypted key is refused, not waited on.
    pem_password_cb* no_passphrase = [](char*, int, int, void*) -> int { return -1; };
    key.reset(PEM_read_bio_PrivateKey(bio.get(), nullptr, no_passphrase, nullptr));
    if (!key) {
      Fail(f.private_key, "not an unencrypted PEM private key (" + OpensslErrors() + ")");
    }
  }

  // The certificate: issued by the identity CA, valid now and past the margin.
  X509Ptr cert = ReadCertificate(f.certificate);
  StorePtr identity_store = StoreOf(f.identity_ca);
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), identity_store.get(), cert.get(), nullptr) != 1) {
    Fail(f.certificate, "cannot be checked (" + OpensslErrors() + ")");
  }
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    Fail(f.certificate, std::string("does not verify against ") + f.identity_ca.string() + ": " +
                            X509_verify_cert_error_string(err));
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    Fail(f.private_key, "is not the key of " + f.certificate.string());
  }
  const Clock::time_point cert_end = TimeOf(X509_get0_notAfter(cert.get()));
  if (cert_end < limit) {
    Fail(f.certificate, "expires " + Iso(cert_end) + ", within the margin of " + margin_text);
  }

  // The documents: signed by the permissions CA; the grant valid past the margin.
  StorePtr permissions_store = StoreOf(f.permissions_ca);
  VerifiedText(f.governance, permissions_store.get(), f.permissions_ca);
  const std::string grant = VerifiedText(f.permissions, permissions_store.get(), f.permissions_ca);
  const Clock::time_point grant_end = GrantEnd(grant, f.permissions);
  if (grant_end < limit) {
    Fail(f.permissions,
         "the grant ends " + Iso(grant_end) + ", within the margin of " + margin_text);
  }

  char name[256];
  X509_NAME_oneline(X509_get_subject_name(cert.get()), name, sizeof name);
  return SecurityCheck{name, std::min(cert_end, grant_end)};
}

void ApplySecurity(const SecurityFiles& f, Qos& qos) {
  dds_qos_t* q = qos.get();
  dds_qset_prop(q, "dds.sec.auth.library.path", Plugin("dds_security_auth").c_str());
  dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(q, "dds.sec.crypto.library.path", Plugin("dds_security_crypto").c_str());
  dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(q, "dds.sec.access.library.path", Plugin("dds_security_ac").c_str());
  dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(q, "dds.sec.auth.identity_ca", FileUri(f.identity_ca).c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", FileUri(f.certificate).c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", FileUri(f.private_key).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions_ca", FileUri(f.permissions_ca).c_str());
  dds_qset_prop(q, "dds.sec.access.governance", FileUri(f.governance).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", FileUri(f.permissions).c_str());
}

}  // namespace shoal::dds
