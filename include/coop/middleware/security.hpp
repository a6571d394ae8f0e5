#pragma once
// DDS Security with Fast DDS's built-in plugins. A secure profile set names the plugins in its
// participant's properties (dds.sec.auth.plugin, ...); the files are per participant, so they
// come from a folder (scripts/make_security.sh) and the participant's identity name in it:
//   DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.p7s,
//   DIR/NAME/cert.pem, DIR/NAME/key.pem, DIR/NAME/permissions.p7s.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

#include "coop/middleware/profiles.hpp"

namespace coop::dds {

/// True when the QoS names an authentication plugin: the participant runs DDS Security.
bool declaresSecurity(const eprosima::fastdds::dds::DomainParticipantQos& qos);

/// True when the set's participant profile (loaded with loadProfileSet) declares DDS Security.
bool profileSetDeclaresSecurity(const ProfileSelection& selection);

/// Adds the file properties of the selection's identity (security_dir, identity) that the
/// profile does not give itself. Throws ProfileError naming the profile and what is missing: the
/// folder, the identity name, or a file (with the command that makes it).
void addSecurityFiles(const ProfileSelection& selection,
                      eprosima::fastdds::dds::DomainParticipantQos& qos);

/// `cli_dir` if given, else COOP_SECURITY_DIR if set, else "".
std::string resolveSecurityDir(const std::string& cli_dir);

}  // namespace coop::dds
