#include "astrodeck/dds/security_check.hpp"

#include <openssl/bio.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <memory>
#include <regex>

namespace astrodeck::dds {
namespace {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

X509Ptr ReadCertificate(const std::string& path) {
  Bio bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) return nullptr;
  return X509Ptr(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
}

Store StoreOf(X509* ca) {
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

// The signed document's content, or why not.
bool VerifiedContent(const std::string& path, X509* permissions_ca, std::string* content, std::string* why) {
  Bio in(BIO_new_file(path.c_str(), "r"));
  if (!in) {
    *why = "cannot be read";
    return false;
  }
  BIO* detached = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &detached));
  Bio detached_owner(detached);
  if (!p7) {
    *why = "is not an S/MIME signed document (sign it with openssl smime -sign, make_security.sh)";
    return false;
  }
  Store store = StoreOf(permissions_ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), detached, out.get(), PKCS7_TEXT) != 1) {
    *why = "its signature does not verify against the permissions CA (tampered, or signed by another CA)";
    return false;
  }
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  content->assign(data, static_cast<std::size_t>(size));
  return true;
}

// "2027-12-22T14:11:28" (UTC) as seconds since 1970; -1 when malformed.
long long ParseIsoUtc(const std::string& text) {
  std::tm tm{};
  if (std::sscanf(text.c_str(), "%d-%d-%dT%d:%d:%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
                  &tm.tm_sec) != 6) {
    return -1;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<long long>(timegm(&tm));
}

std::string SubjectRfc2253(X509* certificate) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(certificate), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

}  // namespace

std::string CheckSecurityFiles(const SecurityFiles& files, long long now_unix_s) {
  const X509Ptr identity_ca = ReadCertificate(files.identity_ca);
  if (!identity_ca) return files.identity_ca + ": not a PEM certificate (the identity CA)";
  const X509Ptr certificate = ReadCertificate(files.identity_certificate);
  if (!certificate) return files.identity_certificate + ": not a PEM certificate";
  const X509Ptr permissions_ca = ReadCertificate(files.permissions_ca);
  if (!permissions_ca) return files.permissions_ca + ": not a PEM certificate (the permissions CA)";

  // The identity certificate: issued by the identity CA, valid now.
  {
    Store store = StoreOf(identity_ca.get());
    StoreCtx context(X509_STORE_CTX_new());
    X509_STORE_CTX_init(context.get(), store.get(), certificate.get(), nullptr);
    X509_STORE_CTX_set_time(context.get(), 0, static_cast<time_t>(now_unix_s));
    if (X509_verify_cert(context.get()) != 1) {
      return files.identity_certificate + ": not accepted by the identity CA " + files.identity_ca + ": " +
             X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get()));
    }
  }
  std::string governance, permissions, why;
  if (!VerifiedContent(files.governance, permissions_ca.get(), &governance, &why)) return files.governance + ": " + why;
  if (!VerifiedContent(files.permissions, permissions_ca.get(), &permissions, &why)) return files.permissions + ": " + why;

  // The identity's grant and its validity.
  const std::string subject = SubjectRfc2253(certificate.get());
  const std::regex grant_pattern(
      "<grant[^>]*>\\s*<subject_name>([^<]*)</subject_name>\\s*<validity>\\s*<not_before>([^<]*)</not_before>\\s*"
      "<not_after>([^<]*)</not_after>");
  for (std::sregex_iterator it(permissions.begin(), permissions.end(), grant_pattern), end; it != end; ++it) {
    std::string name = (*it)[1].str();
    name.erase(std::remove(name.begin(), name.end(), ' '), name.end());
    std::string wanted = subject;
    wanted.erase(std::remove(wanted.begin(), wanted.end(), ' '), wanted.end());
    if (name != wanted) continue;
    const long long not_before = ParseIsoUtc((*it)[2].str());
    const long long not_after = ParseIsoUtc((*it)[3].str());
    if (not_before < 0 || not_after < 0) return files.permissions + ": the grant of " + subject + " has a malformed validity";
    if (now_unix_s < not_before) return files.permissions + ": the grant of " + subject + " is not valid before " + (*it)[2].str();
    if (now_unix_s > not_after) return files.permissions + ": the grant of " + subject + " expired on " + (*it)[3].str() + " (UTC)";
    return "";
  }
  return files.permissions + ": no grant for this identity (" + subject + ")";
}

}  // namespace astrodeck::dds
