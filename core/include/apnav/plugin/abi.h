/* The binary contract between the apnav host and a plugin library.
 *
 * Every plugin library exports exactly one C symbol, APNAV_PLUGIN_ENTRY_NAME, returning a pointer to
 * a static descriptor. The host reads `api_version` and `descriptor_size` first (their offsets never
 * change) and refuses the library on any mismatch before touching another field. Plugin authors do
 * not fill this struct by hand: APNAV_PLUGIN() in apnav/plugin/plugin.hpp does it.
 *
 * The factory returns a C++ object (apnav::Plugin) and reports errors as C++ exceptions, so a plugin
 * must be built with the same C++ toolchain and standard library as the host; `cxx_abi` records it
 * and the host compares it. */
#ifndef APNAV__PLUGIN__ABI_H_
#define APNAV__PLUGIN__ABI_H_

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bump on any change to ApnavPluginDescriptor or to the C++ plugin interfaces. */
#define APNAV_PLUGIN_API_VERSION 1u
#define APNAV_PLUGIN_ENTRY_NAME "apnav_plugin_descriptor"

#define APNAV_PLUGIN_EXPORT __attribute__((visibility("default")))

typedef struct ApnavPluginConfig ApnavPluginConfig;     /* an apnav::config::Node          */
typedef struct ApnavPluginInstance ApnavPluginInstance; /* an apnav::Plugin                */

typedef struct ApnavPluginDescriptor {
  uint32_t api_version;     /* APNAV_PLUGIN_API_VERSION the plugin was built with          */
  uint32_t descriptor_size; /* sizeof(ApnavPluginDescriptor) the plugin was built with     */
  const char* kind;         /* "reward", "sensor", ... (see apnav::plugin_kinds())          */
  const char* name;         /* dotted, unique: "apnav.reward.progress"                       */
  const char* description;  /* one line                                                      */
  const char* cxx_abi;      /* toolchain tag, APNAV_CXX_ABI_TAG                              */
  /* JSON array describing the config keys (key, type, default, doc, constraint, required). */
  const char* (*config_schema_json)(void);
  /* Parses `config` strictly and constructs the plugin; throws apnav::ConfigError on bad config. */
  ApnavPluginInstance* (*create)(const ApnavPluginConfig* config, const char* key_path);
  void (*destroy)(ApnavPluginInstance* instance);
} ApnavPluginDescriptor;

typedef const ApnavPluginDescriptor* (*ApnavPluginEntryFn)(void);

#ifdef __cplusplus
}
#endif

#endif /* APNAV__PLUGIN__ABI_H_ */
