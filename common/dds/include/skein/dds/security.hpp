#pragma once
// DDS Security (Fast DDS's built-in plugins) from a participant's directory of files, as
// deploy/security/make_keys.sh makes them, and the per-UAV partitions its permissions grant.
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace skein::dds {

// The files of one participant's --security directory (make_keys.sh): identity_ca.pem,
// permissions_ca.pem, cert.pem, key.pem, governance.p7s, permissions.p7s, and crl.pem if
// certificates were revoked.
inline constexpr const char* kSecurityFiles[] = {"identity_ca.pem", "permissions_ca.pem", "cert.pem",
                                                 "key.pem",         "governance.p7s",     "permissions.p7s"};
inline constexpr const char* kCrlFile = "crl.pem";

// Adds PKI-DH authentication, Access-Permissions and AES-GCM-GMAC crypto of `dir`'s files to
// `qos`. Throws DdsError naming the option and the file when one is missing.
void addSecurity(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& dir);

// The --security directory of UAV `id` beside the ground station's `ground_dir` (make_keys.sh's
// layout: OUTDIR/ground, OUTDIR/uav<id>).
std::string uavSecurityDir(const std::string& ground_dir, int id);

// What a run says in its first line when it has no --security directory.
inline constexpr const char* kUnsecuredNotice =
    "unsecured: any participant on the domain can read this run and publish into it (no --security)";

// Per-UAV partitions: UAV i's telemetry and plans live in its run partition + ".uav<i>", its status in
// "skein-uav<i>"; readers subscribe to the patterns. Under DDS Security a UAV's permissions grant
// only its own partitions, so a writer's partition names the UAV it may speak for.
std::string uavRunPartition(const std::string& run_partition, int uav_id);
std::string uavRunPartitions(const std::string& run_partition);  // the pattern of all UAVs
std::string uavStatusPartition(int uav_id);
inline constexpr const char* kUavStatusPartitions = "skein-uav*";
// The UAV a writer of these partitions speaks for: the id of its ".uav<i>"/"skein-uav<i>"
// partition, none when it has no such partition (the ground station's writers), -1 when it has
// the partitions of two UAVs.
std::optional<int> uavOfPartitions(const std::vector<std::string>& partitions);

}  // namespace skein::dds
