#include "policy_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool once = [] {
    torch::set_num_threads(1);
    return true;
  }();
  (void)once;
  apnav::fuzz::policy_input(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
