#include "coop/middleware/security.hpp"

#include <sys/stat.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>

#include "coop/middleware/fastdds_compat.hpp"

namespace coop::dds {
namespace {

using compat::Property;
using compat::PropertyPolicy;
using eprosima::fastdds::dds::DomainParticipantQos;

constexpr const char* kAuthPlugin = "dds.sec.auth.plugin";
constexpr const char* kAuth = "dds.sec.auth.builtin.PKI-DH.";
constexpr const char* kAccess = "dds.sec.access.builtin.Access-Permissions.";

const std::string* findProperty(const PropertyPolicy& policy, const std::string& name) {
  for (const Property& p : policy.properties()) {
    if (p.name() == name) {
      return &p.value();
    }
  }
  return nullptr;
}

bool isFile(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

bool declaresSecurity(const DomainParticipantQos& qos) {
  const std::string* plugin = findProperty(qos.properties(), kAuthPlugin);
  return plugin != nullptr && !plugin->empty();
}

bool profileSetDeclaresSecurity(const ProfileSelection& selection) {
  DomainParticipantQos qos;
  return compat::ok(eprosima::fastdds::dds::DomainParticipantFactory::get_instance()
                        ->get_participant_qos_from_profile(selection.name, qos)) &&
         declaresSecurity(qos);
}

void addSecurityFiles(const ProfileSelection& s, DomainParticipantQos& qos) {
  const std::string where = s.file + ": profile '" + s.name + "' declares DDS Security";
  const std::string& dir = s.security_dir;
  const std::string& name = s.identity;
  // Property suffix, and the file in DIR that holds it ("" prefix: shared by every identity).
  struct Entry {
    const char* prefix;
    const char* property;
    std::string file;
  };
  const Entry entries[] = {
      {kAuth, "identity_ca", "identity_ca.pem"},
      {kAuth, "identity_certificate", name + "/cert.pem"},
      {kAuth, "private_key", name + "/key.pem"},
      {kAccess, "permissions_ca", "permissions_ca.pem"},
      {kAccess, "governance", "governance.p7s"},
      {kAccess, "permissions", name + "/permissions.p7s"},
  };
  for (const Entry& e : entries) {
    const std::string property = std::string(e.prefix) + e.property;
    if (findProperty(qos.properties(), property) != nullptr) {
      continue;  // the profile names this file itself
    }
    if (dir.empty()) {
      throw ProfileError(where + " and does not give " + property +
                         ": name the folder of the security files with --security-dir or "
                         "COOP_SECURITY_DIR (scripts/make_security.sh makes one)");
    }
    if (name.empty()) {
      throw ProfileError(where + ": the participant has no identity name for " + property);
    }
    const std::string path = dir + "/" + e.file;
    if (!isFile(path)) {
      throw ProfileError(path + ": missing (" + property + " of participant '" + name +
                         "', profile '" + s.name + "'; scripts/make_security.sh --out " + dir +
                         " makes it, --agents N for agent_1 .. agent_N)");
    }
    qos.properties().properties().emplace_back(property, "file://" + path);
  }
}

std::string resolveSecurityDir(const std::string& cli_dir) {
  const char* env = std::getenv("COOP_SECURITY_DIR");
  const std::string dir = !cli_dir.empty() ? cli_dir : env != nullptr ? env : "";
  // Absolute: Fast DDS opens the files later, from wherever the process runs.
  return dir.empty() ? dir : std::filesystem::absolute(dir).lexically_normal().string();
}

}  // namespace coop::dds
