// The launch loader's field helpers: names, topic names, paths, shown values and a
// parameter's value against its declaration (ParamSpec).
#include "launch_detail.hpp"

#include <filesystem>

namespace fusion::runtime::launch_detail {

bool isIdentifier(const std::string& s) {
  if (s.empty() || s.size() > kMaxIdentifier || s[0] < 'a' || s[0] > 'z') return false;
  for (char ch : s)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_')) return false;
  return true;
}

// /?seg(/seg)*, seg = [A-Za-z0-9_{}]+, at most kMaxTopic characters.
bool isTopicName(const std::string& s) {
  if (s.empty() || s.size() > kMaxTopic) return false;
  std::size_t i = s[0] == '/' ? 1 : 0;
  bool seg = false;
  for (; i < s.size(); ++i) {
    const char ch = s[i];
    if (ch == '/') {
      if (!seg) return false;
      seg = false;
    } else if ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
               ch == '_' || ch == '{' || ch == '}') {
      seg = true;
    } else {
      return false;
    }
  }
  return seg;
}

// A value as a message shows it: quoted, long ones cut (a message must stay readable).
std::string quoted(const std::string& v) {
  if (v.size() <= 80) return "'" + v + "'";
  return "'" + v.substr(0, 60) + "...' (" + std::to_string(v.size()) + " characters)";
}

std::string pathLengthProblem(const std::string& p) {
  if (p.size() > 4095) return "path longer than 4095 characters (" + std::to_string(p.size()) + ")";
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find('/', start), p.size());
    if (end - start > 255)
      return "a name in the path is longer than 255 characters (" + std::to_string(end - start) +
             ")";
    start = end + 1;
  }
  return "";
}

std::string show(const YAML::Node& n) {
  if (!n.IsDefined()) return "";
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return quoted(n.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "";
  }
}

std::string joinKeys(const std::vector<std::string>& keys) {
  std::string s;
  for (const auto& k : keys)
    s += (s.empty() ? "" : ", ") + k;
  return s;
}

std::optional<ParamValue> parseParam(Ctx& c, const YAML::Node& n, const std::string& path,
                                     const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool:
      if (auto b = c.boolean(n, path)) return ParamValue(*b);
      return std::nullopt;
    case ParamType::kInt: {
      auto v = c.integer(n, path);
      if (!v || !c.inRange(n, path, static_cast<double>(*v), spec.min, spec.max, spec.unit))
        return std::nullopt;
      return ParamValue(*v);
    }
    case ParamType::kDouble: {
      auto v = c.number(n, path);
      if (!v || !c.inRange(n, path, *v, spec.min, spec.max, spec.unit)) return std::nullopt;
      return ParamValue(*v);
    }
    case ParamType::kStringMap: {
      if (!n.IsMap()) {
        c.add(n, path, "must be a mapping of names to strings", show(n));
        return std::nullopt;
      }
      StringMap out;
      bool ok = true;
      for (const auto& kv : n) {
        const std::string key = kv.first.Scalar();
        if (!spec.choices.empty() &&
            std::find(spec.choices.begin(), spec.choices.end(), key) == spec.choices.end()) {
          c.add(kv.first, path + "." + key, "unknown key (known: " + joinKeys(spec.choices) + ")",
                key);
          ok = false;
          continue;
        }
        auto v = c.string(kv.second, path + "." + key);
        if (!v) {
          ok = false;
          continue;
        }
        out[key] = *v;
      }
      if (!ok) return std::nullopt;
      return ParamValue(out);
    }
    case ParamType::kString: {
      auto s = c.string(n, path);
      if (!s) return std::nullopt;
      if (spec.path != ParamSpec::Path::kNone && !s->empty()) {
        if (const std::string why = pathLengthProblem(*s); !why.empty()) {
          c.add(n, path, why, show(n));
          return std::nullopt;
        }
        std::filesystem::path fp(*s);
        if (fp.is_relative()) fp = std::filesystem::path(c.base_dir) / fp;
        fp = fp.lexically_normal();
        if (spec.path == ParamSpec::Path::kInput) {
          // Never an exception (a filesystem_error without a location): every failure is said here.
          std::error_code ec;
          const auto st = std::filesystem::status(fp, ec);
          if (st.type() == std::filesystem::file_type::not_found) {
            c.add(n, path, "file or folder not found: " + fp.string(), show(n));
            return std::nullopt;
          }
          if (ec) {
            c.add(n, path, "cannot be read: " + ec.message() + " (" + fp.string() + ")", show(n));
            return std::nullopt;
          }
          // A device (/dev/zero), a FIFO or a socket never ends, or blocks: not a log.
          if (!std::filesystem::is_regular_file(st) && !std::filesystem::is_directory(st)) {
            c.add(n, path,
                  "is not a regular file or folder (a device, FIFO or socket would never end or "
                  "would block): " +
                      fp.string(),
                  show(n));
            return std::nullopt;
          }
        }
        if (spec.validator) {
          const std::string why = spec.validator(fp.string());
          if (!why.empty()) {
            c.add(n, path, why, show(n));
            return std::nullopt;
          }
        }
        return ParamValue(fp.string());
      }
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), *s) == spec.choices.end()) {
        c.add(n, path, "must be one of: " + joinKeys(spec.choices), show(n));
        return std::nullopt;
      }
      return ParamValue(*s);
    }
    case ParamType::kDoubleList: {
      if (!n.IsSequence()) {
        c.add(n, path, "must be a list of numbers", show(n));
        return std::nullopt;
      }
      if (spec.list_size >= 0 && static_cast<int>(n.size()) != spec.list_size) {
        c.add(n, path, "must have " + std::to_string(spec.list_size) + " elements",
              std::to_string(n.size()) + " elements");
        return std::nullopt;
      }
      std::vector<double> out;
      bool ok = true;
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        auto v = c.number(n[i], p);
        if (!v || !c.inRange(n[i], p, *v, spec.min, spec.max, spec.unit)) {
          ok = false;
          continue;
        }
        out.push_back(*v);
      }
      if (!ok) return std::nullopt;
      return ParamValue(out);
    }
  }
  return std::nullopt;
}

}  // namespace fusion::runtime::launch_detail
