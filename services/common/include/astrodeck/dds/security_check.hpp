// Checks a participant's DDS Security files before Fast DDS sees them, so that a refusal
// names its reason. Fast DDS 2.9.1 refuses a bad permissions or governance document with
// "Cannot create participant due to initialization error" and nothing more; this says which
// file, and why: a signature that does not verify against the permissions CA (a tampered
// document, or one signed by another CA), an identity certificate not issued by the identity
// CA or outside its validity, or no grant for the identity's subject, or a grant outside its
// validity (expired). Uses OpenSSL, as Fast DDS' own plugins do.
#pragma once

#include <string>

namespace astrodeck::dds {

struct SecurityFiles {
  std::string identity_ca;           // PEM
  std::string identity_certificate;  // PEM
  std::string permissions_ca;        // PEM
  std::string governance;            // S/MIME signed XML
  std::string permissions;           // S/MIME signed XML
};

// Empty when everything holds at `now_unix_s`; otherwise one line naming the file and the reason.
std::string CheckSecurityFiles(const SecurityFiles& files, long long now_unix_s);

}  // namespace astrodeck::dds
