#include "ros_messages_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  apnav::fuzz::ros_messages_input(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
