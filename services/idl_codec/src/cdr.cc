#include "pivot/idl_codec/cdr.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "cdr_internal.h"

namespace pivot::idl_codec {

CdrError::CdrError(std::string path, size_t offset, const std::string& problem)
    : std::runtime_error(path.empty() ? problem : path + ": " + problem),
      path_(std::move(path)),
      offset_(offset),
      problem_(problem) {}

namespace {

constexpr size_t kNpos = static_cast<size_t>(-1);

// Member path kept as a stack of segments; turned into text only when an error is thrown,
// so the hot path never formats strings.
class Path {
 public:
  void PushMember(const std::string& name) { segs_.push_back({&name, 0}); }
  void PushIndex(uint64_t i) { segs_.push_back({nullptr, i}); }
  void SetIndex(uint64_t i) { segs_.back().index = i; }
  void Pop() { segs_.pop_back(); }
  std::string ToString() const {
    std::string s;
    for (const Seg& g : segs_) {
      if (g.name != nullptr) {
        if (!s.empty()) s += '.';
        s += *g.name;
      } else {
        s += '[' + std::to_string(g.index) + ']';
      }
    }
    return s;
  }

 private:
  struct Seg {
    const std::string* name;
    uint64_t index;
  };
  std::vector<Seg> segs_;
};

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  uint8_t b = 0;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// Smallest number of bytes a value of this type can occupy, to refuse absurd sequence
// counts before allocating anything.
size_t MinWireSize(const Type& type) {
  const Type& t = type.Resolved();
  switch (t.kind) {
    case TypeKind::kString:
    case TypeKind::kSequence:
      return 4;
    case TypeKind::kArray:
      return static_cast<size_t>(t.ElementCount()) * MinWireSize(*t.element);
    case TypeKind::kStruct: {
      size_t n = 0;
      for (const Member* m : t.AllMembers()) n += MinWireSize(*m->type);
      return n;
    }
    default:
      return PrimitiveSize(t.kind);
  }
}

// Replaces bytes that are not well-formed UTF-8 by U+FFFD, so json::dump never throws.
std::string SanitizeUtf8(const char* p, size_t n) {
  std::string out;
  out.reserve(n);
  size_t i = 0;
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  while (i < n) {
    const unsigned char c = u[i];
    size_t len = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4;
      cp = c & 0x07;
    }
    bool ok = len != 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) {
      if ((u[i + k] & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (u[i + k] & 0x3F);
    }
    if (ok) {
      const uint32_t min_cp = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
      ok = cp >= min_cp && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    }
    if (ok) {
      out.append(p + i, len);
      i += len;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

bool IsValidUtf8(const char* p, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (static_cast<unsigned char>(p[i]) >= 0x80) return SanitizeUtf8(p, n) == std::string(p, n);
  }
  return true;
}

template <typename Json>
Json FloatToJson(double v) {
  if (std::isnan(v)) return Json("NaN");
  if (std::isinf(v)) return Json(v > 0 ? "Infinity" : "-Infinity");
  return Json(v);
}

// ---------------------------------------------------------------------------------------
template <typename Json>
class Decoder {
 public:
  Decoder(const uint8_t* data, size_t size, const DecodeOptions& options)
      : data_(data), size_(size), options_(options) {}

  Json Run(const Type& type) {
    if (size_ < 4) {
      throw CdrError("", 0, "payload of " + std::to_string(size_) +
                                " bytes is shorter than the 4-byte encapsulation header");
    }
    const uint16_t rep = static_cast<uint16_t>((data_[0] << 8) | data_[1]);
    switch (rep) {
      case 0x0000: swap_ = HostIsLittleEndian(); break;   // CDR_BE
      case 0x0001: swap_ = !HostIsLittleEndian(); break;  // CDR_LE
      case 0x0006: swap_ = HostIsLittleEndian(); max_align_ = 4; break;   // CDR2_BE
      case 0x0007: swap_ = !HostIsLittleEndian(); max_align_ = 4; break;  // CDR2_LE
      case 0x0002:
      case 0x0003:
        throw CdrError("", 0, "parameter-list (PL_CDR, mutable) encapsulation is not supported");
      case 0x0008: case 0x0009: case 0x000a: case 0x000b:
        throw CdrError("", 0, "XCDR2 delimited/parameter-list encapsulation is not supported");
      default:
        throw CdrError("", 0, "unknown encapsulation identifier 0x" + Hex(rep));
    }
    pos_ = 4;
    Json out = Value(type);
    if (!options_.allow_trailing_bytes && pos_ != size_) {
      throw CdrError("", pos_, std::to_string(size_ - pos_) + " bytes left after the sample");
    }
    return out;
  }

 private:
  static std::string Hex(uint16_t v) {
    static const char* kDigits = "0123456789abcdef";
    std::string s;
    for (int shift = 12; shift >= 0; shift -= 4) s += kDigits[(v >> shift) & 0xF];
    return s;
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw CdrError(path_.ToString(), pos_, problem);
  }

  void Need(size_t n) const {
    if (n > size_ - pos_) {
      Fail("payload truncated: needs " + std::to_string(n) + " bytes at offset " +
           std::to_string(pos_) + ", only " + std::to_string(size_ - pos_) + " left (payload is " +
           std::to_string(size_) + " bytes)");
    }
  }

  void Align(size_t n) {
    if (n > max_align_) n = max_align_;
    const size_t rel = pos_ - 4;
    const size_t pad = (n - rel % n) % n;
    Need(pad);
    pos_ += pad;
  }

  template <typename T>
  T Read() {
    Align(sizeof(T));
    Need(sizeof(T));
    T v;
    if (swap_) {
      uint8_t b[sizeof(T)];
      for (size_t i = 0; i < sizeof(T); ++i) b[i] = data_[pos_ + sizeof(T) - 1 - i];
      std::memcpy(&v, b, sizeof(T));
    } else {
      std::memcpy(&v, data_ + pos_, sizeof(T));
    }
    pos_ += sizeof(T);
    return v;
  }

  Json Value(const Type& type) {
    const Type& t = type.Resolved();
    switch (t.kind) {
      case TypeKind::kBoolean: {
        const uint8_t b = Read<uint8_t>();
        if (b > 1) {
          pos_ -= 1;
          Fail("boolean byte is " + std::to_string(b) + ", expected 0 or 1");
        }
        return Json(b == 1);
      }
      case TypeKind::kOctet:
      case TypeKind::kUInt8: return Json(Read<uint8_t>());
      case TypeKind::kInt8: return Json(Read<int8_t>());
      case TypeKind::kChar: {
        const uint8_t c = Read<uint8_t>();
        if (c < 0x80) return Json(std::string(1, static_cast<char>(c)));
        return Json(c);
      }
      case TypeKind::kInt16: return Json(Read<int16_t>());
      case TypeKind::kUInt16: return Json(Read<uint16_t>());
      case TypeKind::kInt32: return Json(Read<int32_t>());
      case TypeKind::kUInt32: return Json(Read<uint32_t>());
      case TypeKind::kInt64: return Json(Read<int64_t>());
      case TypeKind::kUInt64: return Json(Read<uint64_t>());
      case TypeKind::kFloat32: return FloatToJson<Json>(Read<float>());
      case TypeKind::kFloat64: return FloatToJson<Json>(Read<double>());
      case TypeKind::kEnum: {
        const uint32_t v = Read<uint32_t>();
        for (const Enumerator& e : t.enumerators) {
          if (e.value == v) return Json(e.name);
        }
        return Json(v);
      }
      case TypeKind::kString: return String(t);
      case TypeKind::kSequence: {
        const uint32_t n = Read<uint32_t>();
        if (options_.check_bounds && t.bound != 0 && n > t.bound) {
          pos_ -= 4;
          Fail("sequence has " + std::to_string(n) + " elements, more than its bound " +
               std::to_string(t.bound));
        }
        const size_t min = MinWireSize(*t.element);
        const size_t left = size_ - pos_;
        if ((min == 0 && n > left) || (min != 0 && n > left / min)) {
          pos_ -= 4;
          Fail("sequence count " + std::to_string(n) + " cannot fit in the " +
               std::to_string(left) + " bytes left (payload truncated or corrupt)");
        }
        return Elements(*t.element, n);
      }
      case TypeKind::kArray: {
        // Refuse before allocating when even the smallest encoding cannot fit.
        const uint64_t min = t.ElementCount() * MinWireSize(*t.element);
        if (min > size_ - pos_) {
          Fail("payload truncated: array needs at least " + std::to_string(min) +
               " bytes at offset " + std::to_string(pos_) + ", only " +
               std::to_string(size_ - pos_) + " left");
        }
        return Array(t, 0);
      }
      case TypeKind::kStruct: {
        Json obj = Json::object();
        for (const Member* m : t.AllMembers()) {
          path_.PushMember(m->name);
          obj[m->name] = Value(*m->type);
          path_.Pop();
        }
        return obj;
      }
      case TypeKind::kAlias: break;  // resolved above
    }
    Fail("unsupported type kind");
  }

  Json String(const Type& t) {
    const uint32_t len = Read<uint32_t>();
    if (len == 0) return Json(std::string());  // some writers send 0 for an empty string
    if (len > size_ - pos_) {
      pos_ -= 4;
      Fail("payload truncated or corrupt: string length " + std::to_string(len) +
           " runs past the end of the payload (" +
           std::to_string(size_ - pos_ - 4) + " bytes left)");
    }
    const char* p = reinterpret_cast<const char*>(data_ + pos_);
    const size_t chars = p[len - 1] == '\0' ? len - 1 : len;
    if (options_.check_bounds && t.bound != 0 && chars > t.bound) {
      Fail("string of " + std::to_string(chars) + " characters exceeds its bound " +
           std::to_string(t.bound));
    }
    pos_ += len;
    if (IsValidUtf8(p, chars)) return Json(std::string(p, chars));
    return Json(SanitizeUtf8(p, chars));
  }

  Json Elements(const Type& element, uint64_t n) {
    Json arr = Json::array();
    arr.template get_ref<typename Json::array_t&>().reserve(static_cast<size_t>(n));
    path_.PushIndex(0);
    for (uint64_t i = 0; i < n; ++i) {
      path_.SetIndex(i);
      arr.push_back(Value(element));
    }
    path_.Pop();
    return arr;
  }

  Json Array(const Type& t, size_t dim) {
    if (dim + 1 == t.dims.size()) return Elements(*t.element, t.dims[dim]);
    Json arr = Json::array();
    path_.PushIndex(0);
    for (uint32_t i = 0; i < t.dims[dim]; ++i) {
      path_.SetIndex(i);
      arr.push_back(Array(t, dim + 1));
    }
    path_.Pop();
    return arr;
  }

  const uint8_t* data_;
  size_t size_;
  DecodeOptions options_;
  size_t pos_ = 0;
  bool swap_ = false;
  size_t max_align_ = 8;
  Path path_;
};

// ---------------------------------------------------------------------------------------
template <typename Json>
class Encoder {
 public:
  // `origin` is the buffer offset alignment is measured from (4 after a header, 0 for keys).
  Encoder(std::vector<uint8_t>* out, size_t origin, bool big_endian, const EncodeOptions& options)
      : out_(out), origin_(origin), options_(options) {
    swap_ = big_endian == HostIsLittleEndian();
  }

  void Value(const Type& type, const Json& v) {
    const Type& t = type.Resolved();
    switch (t.kind) {
      case TypeKind::kBoolean: {
        if (v.is_boolean()) {
          Write<uint8_t>(v.template get<bool>() ? 1 : 0);
        } else if (v.is_number_integer() && (v == 0 || v == 1)) {
          Write<uint8_t>(v == 1 ? 1 : 0);
        } else {
          Fail("expected a boolean, got " + Describe(v));
        }
        return;
      }
      case TypeKind::kOctet:
      case TypeKind::kUInt8: Write<uint8_t>(Integer<uint8_t>(v)); return;
      case TypeKind::kInt8: Write<int8_t>(Integer<int8_t>(v)); return;
      case TypeKind::kChar: {
        if (v.is_string()) {
          const auto& s = v.template get_ref<const typename Json::string_t&>();
          if (s.size() != 1) Fail("expected a one-character string for char, got \"" + s + "\"");
          Write<uint8_t>(static_cast<uint8_t>(s[0]));
        } else {
          Write<uint8_t>(Integer<uint8_t>(v));
        }
        return;
      }
      case TypeKind::kInt16: Write<int16_t>(Integer<int16_t>(v)); return;
      case TypeKind::kUInt16: Write<uint16_t>(Integer<uint16_t>(v)); return;
      case TypeKind::kInt32: Write<int32_t>(Integer<int32_t>(v)); return;
      case TypeKind::kUInt32: Write<uint32_t>(Integer<uint32_t>(v)); return;
      case TypeKind::kInt64: Write<int64_t>(Integer<int64_t>(v)); return;
      case TypeKind::kUInt64: Write<uint64_t>(Integer<uint64_t>(v)); return;
      case TypeKind::kFloat32: {
        const double d = Floating(v);
        if (std::isfinite(d) && std::fabs(d) > std::numeric_limits<float>::max()) {
          Fail("value " + std::to_string(d) + " does not fit a float");
        }
        Write<float>(static_cast<float>(d));
        return;
      }
      case TypeKind::kFloat64: Write<double>(Floating(v)); return;
      case TypeKind::kEnum: Write<uint32_t>(EnumValue(t, v)); return;
      case TypeKind::kString: {
        if (!v.is_string()) Fail("expected a string, got " + Describe(v));
        const auto& s = v.template get_ref<const typename Json::string_t&>();
        if (options_.check_bounds && t.bound != 0 && s.size() > t.bound) {
          Fail("string of " + std::to_string(s.size()) + " bytes exceeds its bound " +
               std::to_string(t.bound));
        }
        if (s.size() + 1 > std::numeric_limits<uint32_t>::max()) Fail("string too long for CDR");
        Write<uint32_t>(static_cast<uint32_t>(s.size() + 1));
        out_->insert(out_->end(), s.begin(), s.end());
        out_->push_back(0);
        return;
      }
      case TypeKind::kSequence: {
        if (!v.is_array()) Fail("expected an array for a sequence, got " + Describe(v));
        if (options_.check_bounds && t.bound != 0 && v.size() > t.bound) {
          Fail("sequence of " + std::to_string(v.size()) + " elements exceeds its bound " +
               std::to_string(t.bound));
        }
        Write<uint32_t>(static_cast<uint32_t>(v.size()));
        Elements(*t.element, v, v.size());
        return;
      }
      case TypeKind::kArray: Array(t, v, 0); return;
      case TypeKind::kStruct: Struct(t, v, false); return;
      case TypeKind::kAlias: break;
    }
    Fail("unsupported type kind");
  }

  // Members of a struct; with keys_only, only @key members (RTPS key hash input), and those
  // of struct type are written whole (what fastddsgen 2.3 serializeKey does).
  void Struct(const Type& t, const Json& v, bool keys_only) {
    if (!v.is_object()) Fail("expected an object for struct " + t.name + ", got " + Describe(v));
    const std::vector<const Member*> members = t.AllMembers();
    if (!options_.allow_unknown_members && !keys_only) {
      for (auto it = v.begin(); it != v.end(); ++it) {
        bool known = false;
        for (const Member* m : members) known = known || m->name == it.key();
        if (!known) {
          Fail("struct " + t.name + " has no member '" + it.key() + "'");
        }
      }
    }
    for (const Member* m : members) {
      if (keys_only && !m->is_key) continue;
      path_.PushMember(m->name);
      auto it = v.find(m->name);
      if (it == v.end()) {
        if (!options_.allow_missing_members || keys_only) {
          Fail(std::string(keys_only ? "key " : "") + "member missing");
        }
        Default(*m->type);
      } else {
        Value(*m->type, *it);
      }
      path_.Pop();
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw CdrError(path_.ToString(), kNpos, problem);
  }

  static std::string Describe(const Json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return std::string(v.type_name()) + " " + s;
  }

  void Align(size_t n) {
    const size_t rel = out_->size() - origin_;
    const size_t pad = (n - rel % n) % n;
    out_->insert(out_->end(), pad, 0);
  }

  template <typename T>
  void Write(T value) {
    Align(sizeof(T));
    uint8_t b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (swap_) {
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    out_->insert(out_->end(), b, b + sizeof(T));
  }

  template <typename T>
  T Integer(const Json& v) const {
    if (v.is_number_unsigned()) {
      const uint64_t u = v.template get<uint64_t>();
      if (u > static_cast<uint64_t>(std::numeric_limits<T>::max())) OutOfRange<T>(v);
      return static_cast<T>(u);
    }
    if (v.is_number_integer()) {
      const int64_t i = v.template get<int64_t>();
      if (i < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
          (i > 0 && static_cast<uint64_t>(i) > static_cast<uint64_t>(std::numeric_limits<T>::max()))) {
        OutOfRange<T>(v);
      }
      return static_cast<T>(i);
    }
    if (v.is_number_float()) {
      const double d = v.template get<double>();
      // Only integral values that are exactly representable in T.
      if (!(d == std::floor(d)) || d < static_cast<double>(std::numeric_limits<T>::min()) ||
          d >= static_cast<double>(std::numeric_limits<T>::max()) + 1.0) {
        Fail("expected an integer, got " + Describe(v));
      }
      return static_cast<T>(d);
    }
    Fail("expected an integer, got " + Describe(v));
  }

  template <typename T>
  [[noreturn]] void OutOfRange(const Json& v) const {
    Fail("value " + v.dump() + " out of range [" + std::to_string(std::numeric_limits<T>::min()) +
         ", " + std::to_string(std::numeric_limits<T>::max()) + "]");
  }

  double Floating(const Json& v) const {
    if (v.is_number()) return v.template get<double>();
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (v.is_string()) {
      const auto& s = v.template get_ref<const typename Json::string_t&>();
      if (s == "NaN" || s == "nan") return std::numeric_limits<double>::quiet_NaN();
      if (s == "Infinity" || s == "inf" || s == "+inf") return std::numeric_limits<double>::infinity();
      if (s == "-Infinity" || s == "-inf") return -std::numeric_limits<double>::infinity();
    }
    Fail("expected a number, got " + Describe(v));
  }

  uint32_t EnumValue(const Type& t, const Json& v) const {
    if (v.is_string()) {
      const auto& s = v.template get_ref<const typename Json::string_t&>();
      for (const Enumerator& e : t.enumerators) {
        if (e.name == s) return e.value;
      }
      std::string names;
      for (const Enumerator& e : t.enumerators) names += (names.empty() ? "" : ", ") + e.name;
      Fail("'" + s + "' is not an enumerator of " + t.name + " (" + names + ")");
    }
    if (v.is_number_integer() || v.is_number_unsigned()) return Integer<uint32_t>(v);
    Fail("expected an enumerator name of " + t.name + ", got " + Describe(v));
  }

  void Elements(const Type& element, const Json& arr, size_t n) {
    path_.PushIndex(0);
    for (size_t i = 0; i < n; ++i) {
      path_.SetIndex(i);
      Value(element, arr[i]);
    }
    path_.Pop();
  }

  void Array(const Type& t, const Json& v, size_t dim) {
    const uint32_t n = t.dims[dim];
    if (!v.is_array() || v.size() != n) {
      Fail("expected an array of " + std::to_string(n) + " elements, got " + Describe(v));
    }
    if (dim + 1 == t.dims.size()) {
      Elements(*t.element, v, n);
      return;
    }
    path_.PushIndex(0);
    for (uint32_t i = 0; i < n; ++i) {
      path_.SetIndex(i);
      Array(t, v[i], dim + 1);
    }
    path_.Pop();
  }

  // The value a default-constructed generated object would carry.
  void Default(const Type& type) {
    const Type& t = type.Resolved();
    switch (t.kind) {
      case TypeKind::kString: Write<uint32_t>(1); out_->push_back(0); return;
      case TypeKind::kSequence: Write<uint32_t>(0); return;
      case TypeKind::kArray:
        for (uint64_t i = 0; i < t.ElementCount(); ++i) Default(*t.element);
        return;
      case TypeKind::kStruct:
        for (const Member* m : t.AllMembers()) Default(*m->type);
        return;
      default: {
        const size_t n = PrimitiveSize(t.kind);
        Align(n);
        out_->insert(out_->end(), n, 0);
        return;
      }
    }
  }

  std::vector<uint8_t>* out_;
  size_t origin_;
  EncodeOptions options_;
  bool swap_ = false;
  Path path_;
};

template <typename Json>
std::vector<uint8_t> EncodeImpl(const Type& type, const Json& value, const EncodeOptions& options) {
  std::vector<uint8_t> out;
  out.reserve(256);
  out.push_back(0x00);
  out.push_back(options.big_endian ? 0x00 : 0x01);
  out.push_back(0x00);
  out.push_back(0x00);
  Encoder<Json> enc(&out, 4, options.big_endian, options);
  enc.Value(type, value);
  return out;
}

}  // namespace

nlohmann::json Decode(const Type& type, const uint8_t* data, size_t size,
                      const DecodeOptions& options) {
  return Decoder<nlohmann::json>(data, size, options).Run(type);
}

nlohmann::json Decode(const Type& type, const std::vector<uint8_t>& payload,
                      const DecodeOptions& options) {
  return Decode(type, payload.data(), payload.size(), options);
}

nlohmann::ordered_json DecodeOrdered(const Type& type, const uint8_t* data, size_t size,
                                     const DecodeOptions& options) {
  return Decoder<nlohmann::ordered_json>(data, size, options).Run(type);
}

std::vector<uint8_t> Encode(const Type& type, const nlohmann::json& value,
                            const EncodeOptions& options) {
  return EncodeImpl(type, value, options);
}

std::vector<uint8_t> Encode(const Type& type, const nlohmann::ordered_json& value,
                            const EncodeOptions& options) {
  return EncodeImpl(type, value, options);
}

size_t MaxSerializedSize(const Type& type, size_t current_alignment) {
  const Type& t = type.Resolved();
  const size_t start = current_alignment;
  auto align = [](size_t cur, size_t n) { return (n - cur % n) & (n - 1); };
  switch (t.kind) {
    case TypeKind::kString:
      current_alignment += 4 + align(current_alignment, 4) + (t.bound == 0 ? 255 : t.bound) + 1;
      break;
    case TypeKind::kSequence: {
      current_alignment += 4 + align(current_alignment, 4);
      const size_t n = t.bound == 0 ? 100 : t.bound;
      for (size_t i = 0; i < n; ++i) current_alignment += MaxSerializedSize(*t.element, current_alignment);
      break;
    }
    case TypeKind::kArray:
      for (uint64_t i = 0; i < t.ElementCount(); ++i) {
        current_alignment += MaxSerializedSize(*t.element, current_alignment);
      }
      break;
    case TypeKind::kStruct:
      for (const Member* m : t.AllMembers()) current_alignment += MaxSerializedSize(*m->type, current_alignment);
      break;
    default: {
      const size_t n = PrimitiveSize(t.kind);
      current_alignment += n + align(current_alignment, n);
      break;
    }
  }
  return current_alignment - start;
}

namespace internal {

template <typename Json>
void EncodeKeyMembers(const Type& type, const Json& sample, std::vector<uint8_t>* out) {
  const Type& t = type.Resolved();
  if (t.kind != TypeKind::kStruct) throw CdrError("", kNpos, t.name + " is not a struct");
  EncodeOptions options;
  options.big_endian = true;
  options.allow_unknown_members = true;
  Encoder<Json> enc(out, out->size(), true, options);
  enc.Struct(t, sample, true);
}

template void EncodeKeyMembers<nlohmann::json>(const Type&, const nlohmann::json&,
                                               std::vector<uint8_t>*);
template void EncodeKeyMembers<nlohmann::ordered_json>(const Type&, const nlohmann::ordered_json&,
                                                       std::vector<uint8_t>*);

}  // namespace internal
}  // namespace pivot::idl_codec
