#include "apnav/plugin/registry.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace apnav {
namespace fs = std::filesystem;

void PluginDeleter::operator()(Plugin* p) const {
  if (p == nullptr) return;
  if (destroy != nullptr) destroy(reinterpret_cast<ApnavPluginInstance*>(p));
  else delete p;
}

namespace {

bool valid_name(std::string_view n) {
  // Dotted lowercase identifiers, at least two parts: "apnav.reward.progress", "mylab.sensor.lidar".
  if (n.empty() || n.front() == '.' || n.back() == '.' || n.find('.') == std::string_view::npos)
    return false;
  char prev = '.';
  for (char c : n) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
    if (!ok || (c == '.' && prev == '.')) return false;
    prev = c;
  }
  return true;
}

bool is_elf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  return in.gcount() == 4 && std::memcmp(magic, "\x7f" "ELF", 4) == 0;
}

std::string kinds_list() {
  std::string s;
  for (const auto& k : plugin_kinds()) s += (s.empty() ? "" : ", ") + k.name;
  return s;
}

}  // namespace

fs::path PluginRegistry::builtin_plugin_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&PluginRegistry::builtin_plugin_dir), &info) != 0 &&
      info.dli_fname != nullptr) {
    std::error_code ec;
    fs::path lib = fs::canonical(info.dli_fname, ec);
    if (!ec) return lib.parent_path() / "apnav" / "plugins";
  }
  return {};
}

std::vector<fs::path> PluginRegistry::default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("APNAV_PLUGIN_PATH")) {
    std::string_view s(env);
    while (!s.empty()) {
      auto colon = s.find(':');
      std::string_view part = s.substr(0, colon);
      if (!part.empty()) out.emplace_back(std::string(part));
      if (colon == std::string_view::npos) break;
      s.remove_prefix(colon + 1);
    }
  }
  fs::path builtin = builtin_plugin_dir();
  if (!builtin.empty()) out.push_back(builtin);
  return out;
}

PluginRegistry::PluginRegistry(const std::vector<fs::path>& search_path) { scan(search_path); }

void PluginRegistry::scan(const std::vector<fs::path>& search_path) {
  for (const auto& entry : search_path) {
    search_path_.push_back(entry);
    std::error_code ec;
    std::vector<fs::path> libs;
    if (fs::is_directory(entry, ec)) {
      for (const auto& f : fs::directory_iterator(entry, ec))
        if (f.path().extension() == ".so" && !fs::is_directory(f.path(), ec)) libs.push_back(f.path());
      std::sort(libs.begin(), libs.end());
    } else if (fs::exists(entry, ec)) {
      libs.push_back(entry);
    }
    // A search-path entry that does not exist is normal (an unset user directory): skip it.
    for (const auto& lib : libs) {
      try {
        load_library(lib);
      } catch (const PluginError& e) {
        rejected_.push_back({lib, e.what()});
      }
    }
  }
}

const PluginInfo& PluginRegistry::load_library(const fs::path& library) {
  const std::string lib = library.string();
  std::error_code ec;
  if (!fs::exists(library, ec)) throw PluginError(lib + ": plugin library not found");
  if (!fs::is_regular_file(library, ec))
    throw PluginError(lib + ": expected a shared library file, found a directory or special file");
  if (!is_elf(library))
    throw PluginError(lib + ": not a shared library (expected an ELF .so file, found another kind of file)");

  // RTLD_LOCAL keeps plugins' symbols apart; libraries stay loaded for the life of the process, so
  // plugin objects and their code can never outlive each other.
  void* handle = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    throw PluginError(lib + ": cannot be loaded as a shared library: " + (err ? err : "unknown dlopen error"));
  }
  dlerror();
  void* sym = dlsym(handle, APNAV_PLUGIN_ENTRY_NAME);
  if (sym == nullptr)
    throw PluginError(lib + ": is a shared library but has no entry point '" APNAV_PLUGIN_ENTRY_NAME
                            "' (declare the plugin with APNAV_PLUGIN(Class, name, description))");
  auto entry = reinterpret_cast<ApnavPluginEntryFn>(sym);
  const ApnavPluginDescriptor* d = entry();
  if (d == nullptr) throw PluginError(lib + ": entry point returned no descriptor");
  if (d->api_version != APNAV_PLUGIN_API_VERSION)
    throw PluginError(fmt::format(
        "{}: plugin API version mismatch: expected {}, found {} (rebuild the plugin against this apnav)", lib,
        APNAV_PLUGIN_API_VERSION, d->api_version));
  if (d->descriptor_size != sizeof(ApnavPluginDescriptor))
    throw PluginError(fmt::format(
        "{}: plugin descriptor size mismatch: expected {} bytes, found {} (the plugin was built "
        "against other apnav headers; rebuild it)",
        lib, sizeof(ApnavPluginDescriptor), d->descriptor_size));
  if (d->cxx_abi == nullptr || std::strcmp(d->cxx_abi, APNAV_CXX_ABI_TAG) != 0)
    throw PluginError(fmt::format("{}: C++ toolchain mismatch: expected {}, found {}", lib, APNAV_CXX_ABI_TAG,
                                  d->cxx_abi ? d->cxx_abi : "(none)"));
  if (d->name == nullptr || !valid_name(d->name))
    throw PluginError(fmt::format(
        "{}: invalid plugin name '{}': expected a dotted lowercase name such as apnav.reward.progress", lib,
        d->name ? d->name : ""));
  if (d->kind == nullptr || !is_plugin_kind(d->kind))
    throw PluginError(fmt::format("{}: plugin '{}' has unknown kind '{}': expected one of {}", lib, d->name,
                                  d->kind ? d->kind : "", kinds_list()));
  if (d->create == nullptr || d->destroy == nullptr || d->config_schema_json == nullptr)
    throw PluginError(lib + ": descriptor lacks its factory, destructor or config schema");
  if (const PluginInfo* other = find(d->name)) {
    if (fs::equivalent(other->library, library, ec)) return *other;  // same file again: no-op
    throw PluginError(fmt::format("{}: duplicate plugin name '{}': already provided by {}", lib, d->name,
                                  other->library.string()));
  }

  PluginInfo info;
  info.name = d->name;
  info.kind = d->kind;
  info.description = d->description ? d->description : "";
  info.library = library;
  info.schema = config::schema_from_json(d->config_schema_json());
  info.descriptor = d;
  plugins_.push_back(std::move(info));
  return plugins_.back();
}

const PluginInfo* PluginRegistry::find(std::string_view name) const {
  for (const auto& p : plugins_)
    if (p.name == name) return &p;
  return nullptr;
}

const PluginInfo& PluginRegistry::get(std::string_view name) const {
  if (const PluginInfo* p = find(name)) return *p;
  std::string msg = fmt::format("no plugin named '{}'.\n  searched:", name);
  if (search_path_.empty()) msg += " (nothing)";
  for (const auto& s : search_path_) msg += "\n    " + s.string();
  msg += "\n  plugins found:";
  if (plugins_.empty()) msg += " none";
  for (const auto& p : plugins_) msg += fmt::format("\n    {} ({})", p.name, p.kind);
  for (const auto& r : rejected_) msg += "\n  rejected: " + r.reason;
  msg += "\n  (set APNAV_PLUGIN_PATH to add directories)";
  throw PluginError(msg);
}

void PluginRegistry::check_kind(const PluginInfo& info, std::string_view expected, const std::string& key_path) {
  if (info.kind != expected)
    throw PluginError(fmt::format("{}: plugin '{}' is a {} plugin, but this slot takes a {} plugin", key_path,
                                  info.name, info.kind, expected));
}

void PluginRegistry::throw_not_implementing(const PluginInfo& info, std::string_view kind,
                                            const std::string& key_path) {
  throw PluginError(fmt::format("{}: plugin '{}' ({}) declares kind {} but does not implement its interface",
                                key_path, info.name, info.library.string(), kind));
}

PluginPtr<Plugin> PluginRegistry::create(std::string_view name, const config::Node& config,
                                         const std::string& key_path) const {
  const PluginInfo& info = get(name);
  ApnavPluginInstance* raw = info.descriptor->create(reinterpret_cast<const ApnavPluginConfig*>(&config),
                                                     key_path.c_str());
  if (raw == nullptr) throw PluginError(fmt::format("{}: plugin '{}' failed to construct", key_path, info.name));
  return PluginPtr<Plugin>(reinterpret_cast<Plugin*>(raw), PluginDeleter{info.descriptor->destroy});
}

}  // namespace apnav
