#pragma once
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

}  // namespace pivot::mesh
