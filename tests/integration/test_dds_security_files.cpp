// The --security directory's properties and the per-UAV partitions a receiver binds a sample's
// UAV id to (no network).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "skein/dds/error.hpp"
#include "skein/dds/security.hpp"

namespace skein::dds {
namespace {

namespace fs = std::filesystem;

TEST(SecurityPartitions, AWritersPartitionNamesTheUavItSpeaksFor) {
  const std::string run = "skein-run-123";
  EXPECT_EQ(uavOfPartitions({uavRunPartition(run, 3)}), 3);
  EXPECT_EQ(uavOfPartitions({uavStatusPartition(12)}), 12);
  EXPECT_EQ(uavOfPartitions({run}), std::nullopt) << "the ground station's run partition";
  EXPECT_EQ(uavOfPartitions({}), std::nullopt) << "the default partition";
  EXPECT_EQ(uavOfPartitions({uavRunPartitions(run)}), std::nullopt) << "a reader's pattern names nobody";
  EXPECT_EQ(uavOfPartitions({uavRunPartition(run, 3), uavRunPartition(run, 1)}), -1) << "two UAVs: neither";
  EXPECT_EQ(uavOfPartitions({run, uavRunPartition(run, 1)}), 1);
  EXPECT_EQ(uavOfPartitions({"skein-run-1.uav1x"}), std::nullopt);
}

TEST(SecurityFiles, EachAgentsDirectoryIsBesideTheGroundStations) {
  EXPECT_EQ(uavSecurityDir("/keys/ground", 4), "/keys/uav4");
  EXPECT_EQ(uavSecurityDir("/keys/ground/", 4), "/keys/uav4");
}

TEST(SecurityFiles, TheBuiltinPluginsOfTheDirectorysFiles) {
  const fs::path d = fs::temp_directory_path() / ("skein_security_files_" + std::to_string(::getpid()));
  fs::create_directories(d);
  for (const char* f : kSecurityFiles) {
    if (std::string(f) == "permissions.p7s") continue;
    std::ofstream(d / f) << "x";
  }
  eprosima::fastdds::dds::DomainParticipantQos qos;
  try {
    addSecurity(qos, d.string());
    ADD_FAILURE() << "a directory without permissions.p7s";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("permissions.p7s"), std::string::npos) << e.what();
  }
  std::ofstream(d / "permissions.p7s") << "x";
  std::ofstream(d / kCrlFile) << "x";
  addSecurity(qos, d.string());
  auto value = [&](const std::string& name) {
    for (const auto& p : qos.properties().properties())
      if (p.name() == name) return p.value();
    return std::string();
  };
  EXPECT_EQ(value("dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(value("dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(value("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(value("dds.sec.auth.builtin.PKI-DH.identity_certificate"), "file://" + (d / "cert.pem").string());
  EXPECT_EQ(value("dds.sec.auth.builtin.PKI-DH.identity_crl"), "file://" + (d / kCrlFile).string());
  EXPECT_EQ(value("dds.sec.access.builtin.Access-Permissions.permissions"),
            "file://" + (d / "permissions.p7s").string());
  fs::remove_all(d);
}

}  // namespace
}  // namespace skein::dds
