#include "drivers/pcd/pcd_reader.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/pcd/lzf.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

namespace galibr::drivers {

namespace {

struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  std::size_t offset = 0;  // within a point (binary) or the field's block start (compressed)
};

struct Header {
  std::vector<Field> fields;
  std::size_t width = 0, height = 1, points = 0;
  bool points_given = false;
  std::string data;
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t point_bytes = 0;
};

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::size_t parse_count(const std::string& name, const std::string& key, const std::string& value) {
  char* end = nullptr;
  const long long v = std::strtoll(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || v < 0)
    throw InputError(name, "header " + key + " '" + value + "' is not a non-negative integer");
  return static_cast<std::size_t>(v);
}

Header parse_header(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  Header h;
  std::vector<std::string> sizes, types, counts;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < bytes.size()) {
    std::size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    std::string line(reinterpret_cast<const char*>(bytes.data()) + pos, end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto words = split(line);
    if (words.empty()) continue;
    const std::string key = words[0];
    words.erase(words.begin());
    const std::string where = "header line " + std::to_string(line_no) + " (" + key + ")";
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (const auto& w : words) h.fields.push_back(Field{w});
    } else if (key == "SIZE") {
      sizes = words;
    } else if (key == "TYPE") {
      types = words;
    } else if (key == "COUNT") {
      counts = words;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (words.size() != 1) throw InputError(name, where + ": expected one value");
      const std::size_t v = parse_count(name, key, words[0]);
      if (key == "WIDTH") h.width = v;
      if (key == "HEIGHT") h.height = v;
      if (key == "POINTS") h.points = v, h.points_given = true;
    } else if (key == "DATA") {
      if (words.size() != 1) throw InputError(name, where + ": expected ascii, binary or binary_compressed");
      h.data = words[0];
      h.data_offset = pos;
      break;
    } else {
      throw InputError(name, where + ": unknown header key (expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, "
                                     "HEIGHT, VIEWPOINT, POINTS, DATA)");
    }
  }
  if (h.data.empty()) throw InputError(name, "no DATA line: not a PCD file, or its header is truncated");
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    throw InputError(name, "DATA '" + h.data + "': expected ascii, binary or binary_compressed");
  if (h.fields.empty()) throw InputError(name, "no FIELDS line in the header");
  const std::size_t nf = h.fields.size();
  if (sizes.size() != nf) throw InputError(name, "SIZE has " + std::to_string(sizes.size()) + " entries for " + std::to_string(nf) + " FIELDS");
  if (types.size() != nf) throw InputError(name, "TYPE has " + std::to_string(types.size()) + " entries for " + std::to_string(nf) + " FIELDS");
  if (!counts.empty() && counts.size() != nf)
    throw InputError(name, "COUNT has " + std::to_string(counts.size()) + " entries for " + std::to_string(nf) + " FIELDS");
  std::size_t offset = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    Field& f = h.fields[i];
    f.size = static_cast<int>(parse_count(name, "SIZE", sizes[i]));
    if (types[i].size() != 1) throw InputError(name, "TYPE of field " + f.name + " '" + types[i] + "': expected F, I or U");
    f.type = types[i][0];
    f.count = counts.empty() ? 1 : static_cast<int>(parse_count(name, "COUNT", counts[i]));
    const bool ok = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                    ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!ok)
      throw InputError(name, "field " + f.name + " has TYPE " + std::string(1, f.type) + " SIZE " +
                                 std::to_string(f.size) + ": expected F 4/8, I or U 1/2/4/8");
    if (f.count < 1) throw InputError(name, "field " + f.name + " has COUNT 0");
    f.offset = offset;
    offset += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);
  }
  h.point_bytes = offset;
  if (!h.points_given) h.points = h.width * h.height;
  if (h.width * h.height != h.points)
    throw InputError(name, "WIDTH x HEIGHT = " + std::to_string(h.width * h.height) + " but POINTS = " + std::to_string(h.points));
  return h;
}

double read_value(const std::uint8_t* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      { double v; std::memcpy(&v, p, 8); return v; }
    case 'I':
      if (f.size == 1) { std::int8_t v; std::memcpy(&v, p, 1); return v; }
      if (f.size == 2) { std::int16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 4) { std::int32_t v; std::memcpy(&v, p, 4); return v; }
      { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
    default:
      if (f.size == 1) return *p;
      if (f.size == 2) { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 4) { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
      { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
  }
}

int find_field(const Header& h, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (std::size_t i = 0; i < h.fields.size(); ++i)
      if (h.fields[i].name == n) return static_cast<int>(i);
  return -1;
}

// Fills the cloud from per-point values; value(field, point) gives the first element of a field.
template <class Value>
void fill(const Header& h, const std::string& name, Value value, PcdCloud& cloud) {
  const int ix = find_field(h, {"x"}), iy = find_field(h, {"y"}), iz = find_field(h, {"z"});
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(name, "fields x, y and z are required (FIELDS has no x, y or z)");
  const int ii = find_field(h, {"intensity", "reflectivity"});
  const int ir = find_field(h, {"ring"});
  const int it = find_field(h, {"timestamp", "time", "t"});
  cloud.points.reserve(h.points);
  if (ii >= 0) cloud.intensity.reserve(h.points);
  if (ir >= 0) cloud.ring.reserve(h.points);
  if (it >= 0) cloud.time.reserve(h.points);
  for (std::size_t k = 0; k < h.points; ++k) {
    const Eigen::Vector3f p(static_cast<float>(value(ix, k)), static_cast<float>(value(iy, k)), static_cast<float>(value(iz, k)));
    if (!p.allFinite()) {
      ++cloud.dropped_non_finite;
      continue;
    }
    cloud.points.push_back(p);
    if (ii >= 0) cloud.intensity.push_back(static_cast<float>(value(ii, k)));
    if (ir >= 0) cloud.ring.push_back(static_cast<int>(value(ir, k)));
    if (it >= 0) cloud.time.push_back(value(it, k));
  }
}

}  // namespace

PcdCloud parse_pcd(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  const Header h = parse_header(bytes, name);
  PcdCloud cloud;
  cloud.data_format = h.data;
  for (const auto& f : h.fields) cloud.fields.push_back(f.name);
  const std::uint8_t* data = bytes.data() + h.data_offset;
  const std::size_t available = bytes.size() - h.data_offset;

  if (h.data == "binary") {
    const std::size_t need = h.points * h.point_bytes;
    if (available < need)
      throw InputError(name, "binary data holds " + std::to_string(available) + " bytes, " + std::to_string(h.points) +
                                 " points of " + std::to_string(h.point_bytes) + " bytes need " + std::to_string(need));
    fill(h, name, [&](int f, std::size_t k) { return read_value(data + k * h.point_bytes + h.fields[f].offset, h.fields[f]); }, cloud);
    return cloud;
  }

  if (h.data == "binary_compressed") {
    if (available < 8) throw InputError(name, "binary_compressed data shorter than its 8-byte size header");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, data, 4);
    std::memcpy(&uncompressed, data + 4, 4);
    const std::size_t need = h.points * h.point_bytes;
    if (uncompressed != need)
      throw InputError(name, "binary_compressed declares " + std::to_string(uncompressed) + " uncompressed bytes, " +
                                 std::to_string(h.points) + " points of " + std::to_string(h.point_bytes) + " bytes are " +
                                 std::to_string(need));
    if (available - 8 < compressed)
      throw InputError(name, "binary_compressed declares " + std::to_string(compressed) + " compressed bytes, the file holds " +
                                 std::to_string(available - 8) + " (truncated?)");
    std::vector<std::uint8_t> raw(need);
    std::string error;
    if (need > 0 && !lzf_decompress(data + 8, compressed, raw.data(), raw.size(), &error))
      throw InputError(name, "binary_compressed data is corrupt: " + error);
    // Decompressed, each field's values for all points are stored together, in FIELDS order.
    std::vector<std::size_t> block(h.fields.size());
    std::size_t start = 0;
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
      block[i] = start;
      start += h.points * static_cast<std::size_t>(h.fields[i].size) * static_cast<std::size_t>(h.fields[i].count);
    }
    fill(h, name, [&](int f, std::size_t k) {
      const Field& fd = h.fields[f];
      return read_value(raw.data() + block[f] + k * static_cast<std::size_t>(fd.size) * static_cast<std::size_t>(fd.count), fd);
    }, cloud);
    return cloud;
  }

  // ascii: one point per line, every element of every field, separated by blanks.
  std::size_t values_per_point = 0;
  std::vector<std::size_t> first(h.fields.size());
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    first[i] = values_per_point;
    values_per_point += static_cast<std::size_t>(h.fields[i].count);
  }
  std::vector<double> values;
  values.reserve(h.points * values_per_point);
  const char* p = reinterpret_cast<const char*>(data);
  const char* end = p + available;
  std::size_t line = 0;
  while (p < end && line < h.points) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (eol == nullptr) eol = end;
    std::string text(p, eol);
    p = eol < end ? eol + 1 : end;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream in(text);
    std::size_t n = 0;
    for (std::string w; in >> w; ++n) {
      char* stop = nullptr;
      const double v = std::strtod(w.c_str(), &stop);
      if (stop == w.c_str() || *stop != '\0')
        throw InputError(name, "point " + std::to_string(line) + ": value '" + w + "' is not a number");
      if (n < values_per_point) values.push_back(v);
    }
    if (n != values_per_point)
      throw InputError(name, "point " + std::to_string(line) + " has " + std::to_string(n) + " values, the header's fields need " +
                                 std::to_string(values_per_point));
    ++line;
  }
  if (line != h.points)
    throw InputError(name, "ascii data holds " + std::to_string(line) + " points, the header declares " + std::to_string(h.points));
  fill(h, name, [&](int f, std::size_t k) { return values[k * values_per_point + first[f]]; }, cloud);
  return cloud;
}

PcdCloud read_pcd(const std::filesystem::path& path) {
  return parse_pcd(read_binary_file(path), path.string());
}

}  // namespace galibr::drivers
