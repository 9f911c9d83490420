#pragma once
#include <optional>
#include <string>

namespace pivot::mesh {

/// Where a profile problem is: file, 1-based line (0 if unknown) and what is wrong.
struct ProfileProblem {
  std::string file;
  int line = 0;
  std::string message;
  /// "file:line: message", the form editors and CI logs link to.
  std::string ToString() const;
};

/// Names of the profiles in deploy/profiles/pivot_default.xml every service relies on.
namespace profile {
inline constexpr const char* kParticipant = "pivot.participant";
inline constexpr const char* kStream = "pivot.stream";        ///< 200 Hz state/command
inline constexpr const char* kHeartbeat = "pivot.heartbeat";  ///< health, liveliness
inline constexpr const char* kEvent = "pivot.event";          ///< goals, cancels, e-stop
inline constexpr const char* kLatched = "pivot.latched";      ///< last value per key
inline constexpr const char* kRecord = "pivot.record";        ///< recorder/echo readers
inline constexpr const char* kBulk = "pivot.bulk";            ///< deep-history writers
}  // namespace profile

/// Checks a Fast DDS XML profile file before Fast DDS sees it: well-formed XML, the
/// <dds>/<profiles> structure, known element names at the levels the project uses, known
/// enumerators for QoS kinds, numeric durations and depths. Fast DDS 2.9 itself only logs
/// such errors without a line number, so this is what gives a person a usable message.
/// Returns the first problem found, or nothing if the file is fine.
std::optional<ProfileProblem> ValidateProfileFile(const std::string& path);

/// The profile file a process uses: `flag` if not empty, else env PIVOT_PROFILE, else the
/// project's deploy/profiles/pivot_default.xml (found from the executable's location or the
/// source tree). Throws MeshError if the chosen file does not exist.
std::string ResolveProfilePath(const std::string& flag);

/// Validates and loads `path` into Fast DDS. Loading the same file twice is harmless.
/// Throws MeshError with ProfileProblem::ToString() on any problem.
void LoadProfiles(const std::string& path);

}  // namespace pivot::mesh
