#include "pivot/mesh/profiles.h"

#include <tinyxml2.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "pivot/mesh/errors.h"

namespace pivot::mesh {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

// The elements Fast DDS 2.9 accepts at each level the project's profiles use. Deeper levels
// (transport descriptors, rtps builtin settings) are left to Fast DDS itself.
const std::map<std::string, std::set<std::string>>& KnownChildren() {
  static const std::map<std::string, std::set<std::string>> known = {
      {"dds", {"profiles", "library_settings", "log", "types"}},
      {"profiles",
       {"participant", "data_writer", "data_reader", "topic", "transport_descriptors",
        "domainparticipant_factory", "publisher", "subscriber", "requester", "replier"}},
      {"data_writer",
       {"topic", "qos", "times", "unicastLocatorList", "multicastLocatorList",
        "external_unicast_locators", "ignore_non_matching_locators", "throughputController",
        "historyMemoryPolicy", "propertiesPolicy", "userDefinedID", "entityID",
        "matchedSubscribersAllocation", "reader_filters_allocation"}},
      {"data_reader",
       {"topic", "qos", "times", "unicastLocatorList", "multicastLocatorList",
        "external_unicast_locators", "ignore_non_matching_locators", "expectsInlineQos",
        "historyMemoryPolicy", "propertiesPolicy", "userDefinedID", "entityID",
        "matchedPublishersAllocation"}},
      {"qos",
       {"durability", "liveliness", "reliability", "partition", "deadline", "lifespan",
        "disablePositiveAcks", "latencyBudget", "ownership", "ownershipStrength",
        "publishMode", "data_sharing", "userData", "topicData", "groupData",
        "timeBasedFilter", "destinationOrder", "presentation", "durabilityService",
        "disable_heartbeat_piggyback"}},
      {"topic", {"name", "dataType", "kind", "historyQos", "resourceLimitsQos"}},
      {"participant", {"domainId", "rtps"}},
  };
  return known;
}

const std::map<std::string, std::set<std::string>>& KnownKinds() {
  static const std::map<std::string, std::set<std::string>> kinds = {
      {"reliability", {"RELIABLE", "BEST_EFFORT"}},
      {"durability", {"VOLATILE", "TRANSIENT_LOCAL", "TRANSIENT", "PERSISTENT"}},
      {"historyQos", {"KEEP_LAST", "KEEP_ALL"}},
      {"liveliness", {"AUTOMATIC", "MANUAL_BY_PARTICIPANT", "MANUAL_BY_TOPIC"}},
      {"publishMode", {"SYNCHRONOUS", "ASYNCHRONOUS"}},
      {"ownership", {"SHARED", "EXCLUSIVE"}},
      {"destinationOrder", {"BY_RECEPTION_TIMESTAMP", "BY_SOURCE_TIMESTAMP"}},
  };
  return kinds;
}

bool IsUnsigned(const char* text) {
  if (text == nullptr || *text == '\0') return false;
  for (const char* c = text; *c != '\0'; ++c) {
    if (*c < '0' || *c > '9') return false;
  }
  return true;
}

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  std::optional<ProfileProblem> Check(const XMLElement* element, const std::string& parent) {
    const std::string name = element->Name();
    const auto& known = KnownChildren();
    if (auto it = known.find(parent); it != known.end() && it->second.count(name) == 0) {
      return Problem(element, "unknown element <" + name + "> inside <" + parent + ">");
    }
    if ((parent == "profiles") && (name == "participant" || name == "data_writer" ||
                                   name == "data_reader" || name == "topic") &&
        element->Attribute("profile_name") == nullptr) {
      return Problem(element, "<" + name + "> has no profile_name attribute");
    }
    if (name == "kind") {
      const auto& kinds = KnownKinds();
      if (auto it = kinds.find(parent); it != kinds.end()) {
        const char* text = element->GetText();
        if (text == nullptr || it->second.count(text) == 0) {
          return Problem(element, "<kind> of <" + parent + "> is '" +
                                      std::string(text ? text : "") + "', expected one of " +
                                      Join(it->second));
        }
      }
    }
    if (name == "sec" || name == "nanosec" || name == "depth" || name == "domainId") {
      const char* text = element->GetText();
      const bool infinite =
          text != nullptr && (std::string(text) == "DURATION_INFINITY" ||
                              std::string(text) == "DURATION_INFINITE_SEC" ||
                              std::string(text) == "DURATION_INFINITE_NSEC");
      if (!IsUnsigned(text) && !infinite) {
        return Problem(element, "<" + name + "> must be a non-negative integer, got '" +
                                    std::string(text ? text : "") + "'");
      }
      if (name == "depth" && std::string(text) == "0") {
        return Problem(element, "<depth> must be at least 1");
      }
    }
    for (const XMLElement* child = element->FirstChildElement(); child != nullptr;
         child = child->NextSiblingElement()) {
      if (auto problem = Check(child, name)) return problem;
    }
    return std::nullopt;
  }

  ProfileProblem Problem(const XMLElement* element, const std::string& message) const {
    return ProfileProblem{file_, element ? element->GetLineNum() : 0, message};
  }

 private:
  static std::string Join(const std::set<std::string>& values) {
    std::string out;
    for (const auto& v : values) out += (out.empty() ? "" : ", ") + v;
    return out;
  }
  std::string file_;
};

fs::path ExecutableDir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

std::string ProfileProblem::ToString() const {
  return file + ":" + std::to_string(line) + ": " + message;
}

std::optional<ProfileProblem> ValidateProfileFile(const std::string& path) {
  if (!fs::exists(path)) return ProfileProblem{path, 0, "file does not exist"};
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    return ProfileProblem{path, doc.ErrorLineNum(),
                          std::string("malformed XML: ") + doc.ErrorName()};
  }
  const XMLElement* root = doc.RootElement();
  Checker checker(path);
  if (root == nullptr) return ProfileProblem{path, 0, "no root element"};
  const std::string root_name = root->Name();
  if (root_name == "profiles") {
    for (const XMLElement* c = root->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (auto problem = checker.Check(c, "profiles")) return problem;
    }
    return std::nullopt;
  }
  if (root_name != "dds") {
    return checker.Problem(root, "root element is <" + root_name + ">, expected <dds>");
  }
  for (const XMLElement* c = root->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (auto problem = checker.Check(c, "dds")) return problem;
  }
  return std::nullopt;
}

std::string ResolveProfilePath(const std::string& flag) {
  std::string chosen = flag;
  std::string source = "--profile";
  if (chosen.empty()) {
    if (const char* env = std::getenv("PIVOT_PROFILE"); env != nullptr && *env != '\0') {
      chosen = env;
      source = "PIVOT_PROFILE";
    }
  }
  if (!chosen.empty()) {
    if (!fs::exists(chosen)) throw MeshError(source + ": profile file '" + chosen + "' does not exist");
    return chosen;
  }
  // Executables live in <build>/bin; the source tree is recorded at build time.
  const fs::path candidates[] = {
      ExecutableDir() / "../share/pivot/profiles/pivot_default.xml",
      fs::path(PIVOT_SOURCE_DIR) / "deploy/profiles/pivot_default.xml",
  };
  for (const auto& c : candidates) {
    if (fs::exists(c)) return fs::weakly_canonical(c).string();
  }
  throw MeshError("no Fast DDS profile file: pass --profile or set PIVOT_PROFILE");
}

void LoadProfiles(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(path) != 0) return;
  if (auto problem = ValidateProfileFile(path)) throw MeshError(problem->ToString());
  using eprosima::fastdds::dds::DomainParticipantFactory;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw MeshError(path + ":0: Fast DDS refused the profile file (see its log above)");
  }
  loaded.insert(path);
}

}  // namespace pivot::mesh
