// The multi-host and secure profile files (deploy/profiles/discovery, deploy/security):
// each passes the mesh's profile check, keeps every endpoint profile of pivot_default.xml
// unchanged (only the participant differs: make_profiles.sh regenerates them), and Fast DDS
// creates a participant from it (`pivot topics` on domain 84, one process per file, since
// every file names its participant "pivot.participant").
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "deployment_support.h"
#include "pivot/launch/launch_spec.h"
#include "pivot/mesh/profiles.h"

namespace {

using namespace std::chrono_literals;
using namespace pivot::deployment_test;
using pivot::testing::RunCommand;

// Endpoint profiles of a file, "data_writer:pivot.stream" -> its XML text.
std::map<std::string, std::string> EndpointProfiles(const std::string& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS) << path;
  std::map<std::string, std::string> out;
  const auto* root = doc.RootElement();
  const auto* profiles = root ? root->FirstChildElement("profiles") : nullptr;
  if (profiles == nullptr) return out;
  for (const auto* e = profiles->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    const std::string name = e->Name();
    if (name != "data_writer" && name != "data_reader") continue;
    tinyxml2::XMLPrinter printer;
    e->Accept(&printer);
    out[name + ":" + e->Attribute("profile_name")] = printer.CStr();
  }
  return out;
}

const char* kDiscoveryFiles[] = {"client", "super_client", "unicast_peers", "tcp_gateway", "tcp_remote_operator"};

TEST(DeploymentProfiles, DiscoveryProfilesKeepTheDefaultEndpointsAndLoad) {
  const auto reference = EndpointProfiles(DeployDir() + "/profiles/pivot_default.xml");
  ASSERT_GE(reference.size(), 8u);
  for (const char* name : kDiscoveryFiles) {
    const std::string path = DeployDir() + "/profiles/discovery/" + name + ".xml";
    const auto problem = pivot::mesh::ValidateProfileFile(path);
    EXPECT_FALSE(problem) << (problem ? problem->ToString() : "");
    EXPECT_EQ(EndpointProfiles(path), reference)
        << path << " differs from pivot_default.xml: run deploy/profiles/discovery/make_profiles.sh";
    // Fast DDS accepts the participant (transports, discovery settings): pivot topics runs.
    // A CLIENT with no server up keeps pinging and runs all the same.
    const auto r = RunCommand({"pivot", "topics", "--wait", "0.2"}, {{"PIVOT_PROFILE", path}, {"PIVOT_DOMAIN", "84"}}, 60s);
    EXPECT_EQ(r.exit_code, 0) << path << "\n" << r.output;
  }
}

TEST(DeploymentProfiles, MakePkiWritesSecureProfilesThatLoad) {
  if (RunCommand({"sh", "-c", "command -v openssl"}, {}, 10s).exit_code != 0) GTEST_SKIP() << "no openssl";
  const std::string dir = pivot::testing::MakeTempDir("deployment_pki") + "/pki";
  const auto made = RunCommand({"sh", DeployDir() + "/security/make_pki.sh", dir}, {}, 60s);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const auto reference = EndpointProfiles(DeployDir() + "/profiles/pivot_default.xml");
  for (const char* role : {"robot", "gateway", "operator", "intruder"}) {
    const std::string path = dir + "/profiles/" + role + ".xml";
    const auto problem = pivot::mesh::ValidateProfileFile(path);
    EXPECT_FALSE(problem) << (problem ? problem->ToString() : "");
    EXPECT_EQ(EndpointProfiles(path), reference) << path;
    const auto r = RunCommand({"pivot", "topics", "--wait", "0.2"}, {{"PIVOT_PROFILE", path}, {"PIVOT_DOMAIN", "84"}}, 60s);
    EXPECT_EQ(r.exit_code, 0) << path << "\n" << r.output;
    EXPECT_EQ(r.output.find("SECURITY"), std::string::npos) << path << "\n" << r.output;  // no security errors
  }
  // The documents are signed by the permissions CA.
  for (const char* doc : {"governance", "permissions"}) {
    const auto v = RunCommand({"openssl", "smime", "-verify", "-in", dir + "/" + doc + ".smime", "-CAfile",
                               dir + "/permissions_ca.pem", "-out", "/dev/null"},
                              {}, 30s);
    EXPECT_EQ(v.exit_code, 0) << doc << "\n" << v.output;
  }
  // Never into the source tree.
  const auto refused = RunCommand({"sh", DeployDir() + "/security/make_pki.sh", DeployDir() + "/pki-here"}, {}, 30s);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("inside the source tree"), std::string::npos) << refused.output;
}

// The command of every process of a launch spec under deploy/launch/, in order.
std::vector<std::string> LaunchCommands(const std::string& file) {
  std::vector<std::string> commands;
  for (const auto& p : pivot::launch::LoadLaunchSpec(DeployDir() + "/launch/" + file).processes)
    commands.push_back(p.command);
  return commands;
}

// The per-host launch specs parse and list the roles' processes.
TEST(DeploymentProfiles, HostLaunchSpecsListTheRoles) {
  EXPECT_EQ(LaunchCommands("robot_host.yaml"),
            (std::vector<std::string>{"hrp2_gateway", "pivot_control", "pivot_estimator"}));
  EXPECT_EQ(LaunchCommands("operator_host.yaml"), (std::vector<std::string>{"operator_gateway"}));
  // The one-machine mesh has both hosts' roles.
  EXPECT_EQ(LaunchCommands("local.yaml"),
            (std::vector<std::string>{"hrp2_gateway", "pivot_control", "pivot_estimator", "operator_gateway"}));
}

}  // namespace
