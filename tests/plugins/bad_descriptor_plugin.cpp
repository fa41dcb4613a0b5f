// Hand-written descriptors that the loader must refuse. BAD_KIND selects which field is wrong.
#include "apnav/plugin/policy.hpp"

namespace {
const char* schema() { return "[]"; }
ApnavPluginInstance* create(const ApnavPluginConfig*, const char*) { return nullptr; }
void destroy(ApnavPluginInstance*) {}
}  // namespace

extern "C" APNAV_PLUGIN_EXPORT const ApnavPluginDescriptor* apnav_plugin_descriptor(void) {
  static const ApnavPluginDescriptor d = {
#if BAD_KIND == 1  // API version from the future
      APNAV_PLUGIN_API_VERSION + 41u, static_cast<uint32_t>(sizeof(ApnavPluginDescriptor)), "policy",
      "test.policy.bad_api",
#elif BAD_KIND == 2  // descriptor layout of other headers
      APNAV_PLUGIN_API_VERSION, static_cast<uint32_t>(sizeof(ApnavPluginDescriptor) - 8), "policy",
      "test.policy.bad_size",
#elif BAD_KIND == 3  // a kind the host does not know
      APNAV_PLUGIN_API_VERSION, static_cast<uint32_t>(sizeof(ApnavPluginDescriptor)), "teleporter",
      "test.teleporter.bad_kind",
#endif
      "refused by the loader", APNAV_CXX_ABI_TAG, &schema, &create, &destroy};
  return &d;
}
