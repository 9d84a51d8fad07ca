#include "gltf_validation.h"

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "silbench/core/errors.h"

namespace silbench::sim::render {

void FailGltf(const std::string& path, const std::string& key, const std::string& msg, int line) {
  throw InputError(path, key, line, msg);
}

namespace {

namespace fs = std::filesystem;

// RFC 3986 scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" (also catches "C:").
bool HasScheme(const std::string& uri) {
  if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (char ch : uri) {
    if (ch == ':') return true;
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '+' && ch != '-' && ch != '.') {
      return false;
    }
  }
  return false;
}

// A URI must be a plain relative path inside the asset's folder.
void CheckUri(const std::string& path, const std::string& key, const std::string& uri) {
  if (uri.empty()) FailGltf(path, key, "empty uri");
  if (HasScheme(uri)) {
    FailGltf(
        path, key,
        "URI schemes are not allowed (got '" + uri.substr(0, 40) + "'); use a relative file name");
  }
  if (uri[0] == '/' || uri[0] == '\\')
    FailGltf(path, key, "absolute paths are not allowed: '" + uri + "'");
  if (uri.find("..") != std::string::npos)
    FailGltf(path, key, "'..' is not allowed in '" + uri + "'");
  if (uri.find('%') != std::string::npos)
    FailGltf(path, key, "percent-encoded URIs are not allowed");
}

int LineOfOffset(const std::string& text, std::size_t offset) {
  int line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

// Refuses JSON nested deeper than `max_depth` arrays and objects (tinygltf converts `extras`
// recursively, so a deep file would overflow the stack), scanning the text itself.
void CheckNesting(const std::string& path, const std::string& text, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        FailGltf(path, "",
                 "JSON nested deeper than " + std::to_string(max_depth) + " arrays and objects",
                 LineOfOffset(text, i));
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// A non-negative integer member `name` of `o` (`fallback` when absent).
std::uint64_t Count(const std::string& path, const nlohmann::json& o, const std::string& key,
                    const char* name, std::uint64_t fallback) {
  if (!o.contains(name)) return fallback;
  if (!o[name].is_number_unsigned())
    FailGltf(path, key + "." + name, "must be a non-negative integer");
  return o[name].get<std::uint64_t>();
}

// The array member `name` of the glTF (empty when absent), each element an object.
const nlohmann::json& Objects(const std::string& path, const nlohmann::json& j, const char* name) {
  static const nlohmann::json empty = nlohmann::json::array();
  if (!j.contains(name)) return empty;
  const nlohmann::json& a = j[name];
  if (!a.is_array()) FailGltf(path, name, "must be an array");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_object())
      FailGltf(path, std::string(name) + "[" + std::to_string(i) + "]", "must be an object");
  }
  return a;
}

// Every bufferView inside its buffer, every accessor inside its bufferView, every image's
// bufferView in range: tinygltf decodes images from bufferViews without a bounds check.
void CheckViews(const std::string& path, const nlohmann::json& j) {
  const nlohmann::json& buffers = Objects(path, j, "buffers");
  const nlohmann::json& views = Objects(path, j, "bufferViews");
  std::vector<std::uint64_t> view_length;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string key = "bufferViews[" + std::to_string(i) + "]";
    const auto& v = views[i];
    if (!v.contains("buffer")) FailGltf(path, key + ".buffer", "missing");
    const std::uint64_t b = Count(path, v, key, "buffer", 0);
    if (b >= buffers.size()) {
      FailGltf(path, key + ".buffer",
               "buffer " + std::to_string(b) + " out of range (" + std::to_string(buffers.size()) +
                   " buffers)");
    }
    const std::uint64_t offset = Count(path, v, key, "byteOffset", 0);
    if (!v.contains("byteLength")) FailGltf(path, key + ".byteLength", "missing");
    const std::uint64_t length = Count(path, v, key, "byteLength", 0);
    const std::uint64_t buffer_length = buffers[b]["byteLength"].get<std::uint64_t>();
    if (offset > buffer_length || length > buffer_length - offset) {
      FailGltf(path, key,
               "byteOffset " + std::to_string(offset) + " + byteLength " + std::to_string(length) +
                   " lies past the end of its buffer (buffers[" + std::to_string(b) + "], " +
                   std::to_string(buffer_length) + " bytes)");
    }
    const std::uint64_t stride = Count(path, v, key, "byteStride", 0);
    if (stride != 0 && (stride < 4 || stride > 252))
      FailGltf(path, key + ".byteStride", "must be 4..252");
    view_length.push_back(length);
  }
  const nlohmann::json& accessors = Objects(path, j, "accessors");
  for (std::size_t i = 0; i < accessors.size(); ++i) {
    const std::string key = "accessors[" + std::to_string(i) + "]";
    const auto& a = accessors[i];
    if (!a.contains("bufferView")) continue;  // all zeros (or sparse: refused when read)
    const std::uint64_t v = Count(path, a, key, "bufferView", 0);
    if (v >= views.size()) FailGltf(path, key + ".bufferView", "out of range");
    if (Count(path, a, key, "byteOffset", 0) > view_length[v])
      FailGltf(path, key + ".byteOffset", "lies past the end of its bufferView");
    const std::uint64_t count = Count(path, a, key, "count", 0);
    if (count > view_length[v]) {
      FailGltf(path, key + ".count",
               "count " + std::to_string(count) + " extends past the end of its bufferView (" +
                   std::to_string(view_length[v]) + " bytes)");
    }
  }
  const nlohmann::json& images = Objects(path, j, "images");
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string key = "images[" + std::to_string(i) + "]";
    const auto& im = images[i];
    if (im.contains("bufferView")) {
      if (Count(path, im, key, "bufferView", 0) >= views.size())
        FailGltf(path, key + ".bufferView", "out of range");
      if (im.contains("uri")) FailGltf(path, key, "has both a uri and a bufferView");
    } else if (!im.contains("uri")) {
      FailGltf(path, key, "needs a uri or a bufferView");
    }
  }
}

}  // namespace

// Checks the JSON before tinygltf touches any file it names.
void PreValidateGltf(const std::string& path, const std::string& text, const GltfLimits& limits) {
  CheckNesting(path, text, limits.max_json_depth);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    FailGltf(path, "", std::string("invalid JSON: ") + e.what(), LineOfOffset(text, e.byte));
  } catch (const nlohmann::json::exception& e) {
    // A number beyond double's range (1E584) is out_of_range, not a parse_error.
    FailGltf(path, "", std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object()) FailGltf(path, "", "a glTF file must be a JSON object");
  const fs::path dir = fs::path(path).parent_path();
  std::size_t total = 0;
  if (j.contains("buffers")) {
    if (!j["buffers"].is_array()) FailGltf(path, "buffers", "must be an array");
    for (std::size_t i = 0; i < j["buffers"].size(); ++i) {
      const auto& b = j["buffers"][i];
      const std::string key = "buffers[" + std::to_string(i) + "]";
      if (!b.is_object()) FailGltf(path, key, "must be an object");
      if (!b.contains("byteLength") || !b["byteLength"].is_number_unsigned()) {
        FailGltf(path, key + ".byteLength", "must be a non-negative integer");
      }
      const auto len = b["byteLength"].get<std::uint64_t>();
      if (len > limits.max_buffer_bytes) {
        FailGltf(path, key + ".byteLength",
                 "buffer of " + std::to_string(len) + " bytes exceeds the limit of " +
                     std::to_string(limits.max_buffer_bytes));
      }
      total += static_cast<std::size_t>(len);
      if (total > limits.max_total_bytes)
        FailGltf(path, key, "buffers exceed the total size limit");
      if (!b.contains("uri") || !b["uri"].is_string())
        FailGltf(path, key + ".uri", "a .gltf buffer needs a uri");
      const std::string uri = b["uri"].get<std::string>();
      CheckUri(path, key + ".uri", uri);
      std::error_code ec;
      const fs::path file = dir / uri;
      if (!fs::is_regular_file(file, ec))
        FailGltf(path, key + ".uri", "file not found: " + file.string());
      const auto size = fs::file_size(file, ec);
      if (ec || size < len) {
        FailGltf(path, key + ".uri",
                 "file " + file.string() + " has " + std::to_string(size) +
                     " bytes, byteLength says " + std::to_string(len));
      }
    }
  }
  if (j.contains("images")) {
    if (!j["images"].is_array()) FailGltf(path, "images", "must be an array");
    for (std::size_t i = 0; i < j["images"].size(); ++i) {
      const auto& im = j["images"][i];
      const std::string key = "images[" + std::to_string(i) + "]";
      if (!im.is_object()) FailGltf(path, key, "must be an object");
      if (im.contains("uri")) {
        if (!im["uri"].is_string()) FailGltf(path, key + ".uri", "must be a string");
        const std::string uri = im["uri"].get<std::string>();
        CheckUri(path, key + ".uri", uri);
        std::error_code ec;
        const fs::path file = dir / uri;
        if (!fs::is_regular_file(file, ec))
          FailGltf(path, key + ".uri", "file not found: " + file.string());
        if (fs::file_size(file, ec) > limits.max_buffer_bytes)
          FailGltf(path, key + ".uri", "image file too large");
      }
    }
  }
  CheckViews(path, j);
}

}  // namespace silbench::sim::render
