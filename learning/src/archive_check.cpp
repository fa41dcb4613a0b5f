#include "archive_check.hpp"

#include <fmt/format.h>
#include <unzip.h>

#include <array>
#include <memory>
#include <vector>

#include "apnav/error.hpp"

namespace apnav::learning {

void verify_archive(const std::filesystem::path& file, std::string_view what) {
  // minizip (zlib's contrib) does the reading: unzCloseCurrentFile reports a CRC mismatch once an
  // entry has been read to its end.
  std::unique_ptr<void, int (*)(unzFile)> zip(unzOpen64(file.string().c_str()), unzClose);
  if (!zip) throw Error(fmt::format("{}: not a {} (not a zip archive: damaged, cut short, or another kind of file)", file.string(), what));
  std::vector<char> buffer(1u << 20);
  std::array<char, 512> name{};
  for (int r = unzGoToFirstFile(zip.get()); r == UNZ_OK; r = unzGoToNextFile(zip.get())) {
    unz_file_info64 info{};
    if (unzGetCurrentFileInfo64(zip.get(), &info, name.data(), name.size() - 1, nullptr, 0, nullptr, 0) != UNZ_OK ||
        unzOpenCurrentFile(zip.get()) != UNZ_OK)
      throw Error(fmt::format("{}: {} is damaged: an entry of its zip directory cannot be opened", file.string(), what));
    int n = 0;
    while ((n = unzReadCurrentFile(zip.get(), buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) {
    }
    const int closed = unzCloseCurrentFile(zip.get());
    if (n < 0 || closed == UNZ_CRCERROR)
      throw Error(fmt::format("{}: {} is damaged: entry '{}' {} (the file changed after it was written; restore it "
                              "or write it again)",
                              file.string(), what, name.data(), n < 0 ? "cannot be read" : "fails its CRC-32 check"));
  }
}

}  // namespace apnav::learning
