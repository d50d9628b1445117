#include "skein/dds/security.hpp"

#include <filesystem>

#include "skein/dds/error.hpp"

namespace skein::dds {

namespace {

void set(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& name, const std::string& value) {
  qos.properties().properties().emplace_back(name, value);
}

std::optional<int> idAfter(const std::string& s, const std::string& marker) {
  const auto at = s.rfind(marker);
  if (at == std::string::npos) return std::nullopt;
  const std::string digits = s.substr(at + marker.size());
  if (digits.empty() || digits.size() > 6 || digits.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stoi(digits);
}

}  // namespace

void addSecurity(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path d = fs::absolute(dir);
  for (const char* f : kSecurityFiles)
    if (!fs::is_regular_file(d / f))
      throw DdsError("--security " + dir + ": no " + f + " there (deploy/security/make_keys.sh makes it)");
  auto uri = [&](const char* f) { return "file://" + (d / f).string(); };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  set(qos, "dds.sec.auth.plugin", "builtin.PKI-DH");
  set(qos, auth + "identity_ca", uri("identity_ca.pem"));
  set(qos, auth + "identity_certificate", uri("cert.pem"));
  set(qos, auth + "private_key", uri("key.pem"));
  if (fs::is_regular_file(d / kCrlFile)) set(qos, auth + "identity_crl", uri(kCrlFile));
  set(qos, "dds.sec.access.plugin", "builtin.Access-Permissions");
  set(qos, access + "permissions_ca", uri("permissions_ca.pem"));
  set(qos, access + "governance", uri("governance.p7s"));
  set(qos, access + "permissions", uri("permissions.p7s"));
  set(qos, "dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

std::string uavSecurityDir(const std::string& ground_dir, int id) {
  const std::filesystem::path g = std::filesystem::absolute(ground_dir).lexically_normal();
  const std::filesystem::path parent = g.has_filename() ? g.parent_path() : g.parent_path().parent_path();
  return (parent / ("uav" + std::to_string(id))).string();
}

std::string uavRunPartition(const std::string& run_partition, int uav_id) {
  return run_partition + ".uav" + std::to_string(uav_id);
}
std::string uavRunPartitions(const std::string& run_partition) { return run_partition + ".uav*"; }
std::string uavStatusPartition(int uav_id) { return "skein-uav" + std::to_string(uav_id); }

std::optional<int> uavOfPartitions(const std::vector<std::string>& partitions) {
  std::optional<int> uav;
  for (const std::string& p : partitions) {
    std::optional<int> id;
    if (p.rfind("skein-uav", 0) == 0) id = idAfter(p, "skein-uav");
    else if (p.rfind("skein-run-", 0) == 0) id = idAfter(p, ".uav");
    if (!id) continue;
    if (uav && *uav != *id) return -1;  // the partitions of two UAVs: it speaks for neither
    uav = id;
  }
  return uav;
}

}  // namespace skein::dds
