#pragma once
#include <cstddef>
#include <optional>
#include <string>

namespace pivot::mesh {

/// Largest domain id Fast DDS accepts with the default port mapping.
constexpr int kMaxDomainId = 232;

/// The domain id a process uses (DESIGN §2): the `--domain` flag if given, else the
/// environment variable PIVOT_DOMAIN, else 0. Throws MeshError naming the source if the
/// value is not an integer in [0, kMaxDomainId].
int ResolveDomain(std::optional<int> flag);

/// Parses a domain id, throwing MeshError("<source>: ...") if it is not valid.
int ParseDomain(const std::string& text, const std::string& source);

/// Longest robot name (it travels in Heartbeat.robot, a string<64>).
constexpr size_t kMaxRobotNameLength = 63;

/// The robot a process serves (DESIGN §9, several robots): the `--robot` flag if not empty,
/// else the environment variable PIVOT_ROBOT, else "" (no name). A named robot's topics live
/// in the DDS partition of that name; the unnamed robot uses the default partition, so a
/// single robot keeps DESIGN §3's contract for clients that know nothing of partitions.
/// Throws MeshError naming the source if the name is not valid (ValidateRobotName).
std::string ResolveRobot(const std::string& flag);

/// Throws MeshError("<source>: ...") unless `name` is empty or 1..kMaxRobotNameLength
/// characters of [A-Za-z0-9_-]. No wildcards: DDS matches partition names as patterns, and a
/// robot called "*" would hear every robot.
void ValidateRobotName(const std::string& name, const std::string& source);

}  // namespace pivot::mesh
