#include "iahrl/graph/raw_type.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "iahrl/graph/errors.hpp"

namespace iahrl::graph {

RawType::RawType(const std::string& dds_type_name) {
  setName(dds_type_name.c_str());
  m_typeSize = 4096;  // an initial payload size; pools grow as needed (PREALLOCATED_WITH_REALLOC)
  m_isGetKeyDefined = false;
}

bool RawType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto& bytes = static_cast<RawSample*>(data)->data;
  if (bytes.size() > payload->max_size) return false;
  std::memcpy(payload->data, bytes.data(), bytes.size());
  payload->length = static_cast<uint32_t>(bytes.size());
  payload->encapsulation = bytes.size() > 1 && bytes[1] == 0 ? CDR_BE : CDR_LE;
  return true;
}

bool RawType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  auto& bytes = static_cast<RawSample*>(data)->data;
  bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> RawType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<uint32_t>(static_cast<RawSample*>(data)->data.size()); };
}

void* RawType::createData() { return new RawSample(); }

void RawType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) { return false; }

// --- CDR printing --------------------------------------------------------------------------

namespace {

struct FieldDef {
  std::string type;  // primitive or "pkg/Type"
  std::string name;
  enum class Kind { kScalar, kFixed, kSequence } kind = Kind::kScalar;
  std::size_t size = 0;
};

using Schema = std::map<std::string, std::vector<FieldDef>>;  // "pkg/Type" -> fields

const std::map<std::string, std::size_t>& primitive_sizes() {
  static const std::map<std::string, std::size_t> m = {
      {"bool", 1},  {"byte", 1},   {"char", 1},    {"int8", 1},   {"uint8", 1},
      {"int16", 2}, {"uint16", 2}, {"int32", 4},   {"uint32", 4}, {"float32", 4},
      {"int64", 8}, {"uint64", 8}, {"float64", 8}, {"string", 0}, {"wstring", 0}};
  return m;
}

std::string package_of(const std::string& type) { return type.substr(0, type.find('/')); }

// "pkg/msg/T" or "pkg/T" -> "pkg/T"
std::string short_type(const std::string& t) {
  const auto a = t.find('/');
  const auto b = t.rfind('/');
  return a == b ? t : t.substr(0, a) + "/" + t.substr(b + 1);
}

std::vector<FieldDef> parse_msg(const std::string& text, const std::string& pkg) {
  std::vector<FieldDef> fields;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string type, name;
    if (!(ls >> type >> name)) continue;
    if (name.find('=') != std::string::npos) continue;  // a constant
    FieldDef f;
    f.name = name;
    if (auto br = type.find('['); br != std::string::npos) {
      const std::string inside = type.substr(br + 1, type.size() - br - 2);
      type.resize(br);
      if (inside.empty() || inside.rfind("<=", 0) == 0) {
        f.kind = FieldDef::Kind::kSequence;
      } else {
        f.kind = FieldDef::Kind::kFixed;
        f.size = std::stoul(inside);
      }
    }
    if (auto le = type.find("<="); le != std::string::npos) type.resize(le);  // bounded string
    if (!primitive_sizes().count(type) && type.find('/') == std::string::npos) {
      type = pkg + "/" + type;
    }
    f.type = type;
    fields.push_back(f);
  }
  return fields;
}

Schema parse_definition(const std::string& definition, const std::string& root) {
  Schema schema;
  const std::string sep = std::string(80, '=') + "\n";
  std::string current = short_type(root);
  std::size_t pos = 0;
  while (true) {
    const std::size_t next = definition.find(sep, pos);
    const std::string chunk =
        definition.substr(pos, next == std::string::npos ? std::string::npos : next - pos);
    schema[current] = parse_msg(chunk, package_of(current));
    if (next == std::string::npos) break;
    pos = next + sep.size();
    const std::size_t eol = definition.find('\n', pos);
    std::string header = definition.substr(pos, eol - pos);  // "MSG: pkg/Type"
    current = short_type(header.substr(header.find(' ') + 1));
    pos = eol + 1;
  }
  return schema;
}

class CdrReader {
 public:
  explicit CdrReader(const std::vector<uint8_t>& payload) : p_(payload) {
    if (p_.size() < 4) throw GraphError("payload shorter than the CDR header");
    if (p_[1] != 1) throw GraphError("only little-endian CDR is supported");
    pos_ = 4;
  }
  const uint8_t* take(std::size_t size, std::size_t align) {
    if (align > 1) pos_ = 4 + (pos_ - 4 + align - 1) / align * align;
    if (pos_ + size > p_.size()) throw GraphError("payload ends inside a field");
    const uint8_t* out = p_.data() + pos_;
    pos_ += size;
    return out;
  }
  uint32_t u32() {
    uint32_t v;
    std::memcpy(&v, take(4, 4), 4);
    return v;
  }

 private:
  const std::vector<uint8_t>& p_;
  std::size_t pos_ = 0;
};

std::string json_string(const std::string& str) {
  std::string out = "\"";
  for (const unsigned char ch : str) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof(esc), "\\u%04x", ch);
      out += esc;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

// One primitive value as YAML or (json) as JSON: strings quoted and escaped, NaN and infinities
// as null (JSON has no such numbers).
std::string primitive(CdrReader& r, const std::string& type, bool json = false) {
  std::ostringstream s;
  s.precision(17);
  if (type == "string" || type == "wstring") {
    const uint32_t n = r.u32();
    const uint8_t* b = r.take(n, 1);
    std::string str(reinterpret_cast<const char*>(b), n > 0 ? n - 1 : 0);
    return json ? json_string(str) : "'" + str + "'";
  }
  const std::size_t size = primitive_sizes().at(type);
  const uint8_t* b = r.take(size, size);
  if (type == "bool") return *b ? "true" : "false";
  if (type == "float32" || type == "float64") {
    double v;
    if (type == "float32") {
      float f;
      std::memcpy(&f, b, 4);
      v = f;
      s.precision(9);
    } else {
      std::memcpy(&v, b, 8);
    }
    if (json && !std::isfinite(v)) return "null";
    s << v;
    return s.str();
  }
  const bool is_signed = type[0] == 'i';
  uint64_t u = 0;
  std::memcpy(&u, b, size);
  if (is_signed) {
    const int shift = 64 - static_cast<int>(size) * 8;
    s << (static_cast<int64_t>(u << shift) >> shift);
  } else {
    s << u;
  }
  return s.str();
}

void print_struct(const Schema& schema, const std::string& type, CdrReader& r,
                  const std::string& indent, std::size_t max_array, std::ostringstream& out);

void print_field(const Schema& schema, const FieldDef& f, CdrReader& r, const std::string& indent,
                 std::size_t max_array, std::ostringstream& out) {
  const bool prim = primitive_sizes().count(f.type) > 0;
  if (f.kind == FieldDef::Kind::kScalar) {
    if (prim) {
      out << indent << f.name << ": " << primitive(r, f.type) << "\n";
    } else {
      out << indent << f.name << ":\n";
      print_struct(schema, f.type, r, indent + "  ", max_array, out);
    }
    return;
  }
  const std::size_t n = f.kind == FieldDef::Kind::kFixed ? f.size : r.u32();
  if (prim) {
    out << indent << f.name << ": [";
    for (std::size_t i = 0; i < n; ++i) {
      const std::string v = primitive(r, f.type);
      if (max_array == 0 || i < max_array) out << (i ? ", " : "") << v;
      if (max_array != 0 && i == max_array && n > max_array) out << ", ...";
    }
    out << "]\n";
    return;
  }
  out << indent << f.name << ":" << (n == 0 ? " []" : "") << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    std::ostringstream element;
    print_struct(schema, f.type, r, indent + "  ", max_array, element);
    if (max_array != 0 && i >= max_array) {
      if (i == max_array) out << indent << "- ...\n";
      continue;
    }
    std::string e = element.str();
    if (e.size() >= indent.size() + 2) e.replace(indent.size(), 2, "- ");
    out << e;
  }
}

void print_struct(const Schema& schema, const std::string& type, CdrReader& r,
                  const std::string& indent, std::size_t max_array, std::ostringstream& out) {
  auto it = schema.find(type);
  if (it == schema.end()) throw GraphError("the definition lacks " + type);
  for (const FieldDef& f : it->second) print_field(schema, f, r, indent, max_array, out);
}

void json_struct(const Schema& schema, const std::string& type, CdrReader& r, std::string& out) {
  auto it = schema.find(type);
  if (it == schema.end()) throw GraphError("the definition lacks " + type);
  out += '{';
  bool first = true;
  for (const FieldDef& f : it->second) {
    if (!first) out += ',';
    first = false;
    out += json_string(f.name);
    out += ':';
    const bool prim = primitive_sizes().count(f.type) > 0;
    if (f.kind == FieldDef::Kind::kScalar) {
      if (prim)
        out += primitive(r, f.type, true);
      else
        json_struct(schema, f.type, r, out);
      continue;
    }
    const std::size_t n = f.kind == FieldDef::Kind::kFixed ? f.size : r.u32();
    out += '[';
    for (std::size_t i = 0; i < n; ++i) {
      if (i) out += ',';
      if (prim)
        out += primitive(r, f.type, true);
      else
        json_struct(schema, f.type, r, out);
    }
    out += ']';
  }
  out += '}';
}

}  // namespace

std::string cdr_to_json(const std::string& definition, const std::string& root_type,
                        const std::vector<uint8_t>& payload) {
  const Schema schema = parse_definition(definition, root_type);
  CdrReader r(payload);
  std::string out;
  json_struct(schema, short_type(root_type), r, out);
  return out;
}

std::string cdr_to_yaml(const std::string& definition, const std::string& root_type,
                        const std::vector<uint8_t>& payload, std::size_t max_array) {
  const Schema schema = parse_definition(definition, root_type);
  CdrReader r(payload);
  std::ostringstream out;
  print_struct(schema, short_type(root_type), r, "", max_array, out);
  return out.str();
}

}  // namespace iahrl::graph
