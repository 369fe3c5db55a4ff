// libFuzzer target: the input is an SQLite file, written to one temporary
// file per process and imported with formats::ImportAsrRecording. The
// importer must return demonstrations or throw formats::FormatError; any
// other exception escapes and aborts, as do sanitizer reports. The seed
// corpus holds small valid recordings of both schema generations
// (make_corpus.sh), so mutations reach the importer's row handling.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "formats/asr_recording.h"

namespace {

// The scratch file, removed at exit (with SQLite's journal files).
class ScratchFile {
 public:
  ScratchFile() {
    std::string pattern = "/tmp/fuzz_asr_recording.XXXXXX";
    const int fd = mkstemp(pattern.data());
    if (fd < 0) {
      std::perror("fuzz_asr_recording: mkstemp");
      std::abort();
    }
    close(fd);
    path_ = pattern;
  }
  ~ScratchFile() {
    unlink(path_.c_str());
    RemoveJournals();
  }
  // An input whose header says WAL makes SQLite leave -wal and -shm files.
  void RemoveJournals() const {
    unlink((path_ + "-wal").c_str());
    unlink((path_ + "-shm").c_str());
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    std::FILE* file = std::fopen(path_.c_str(), "wb");
    if (file == nullptr || std::fwrite(data, 1, size, file) != size || std::fclose(file) != 0) {
      std::perror("fuzz_asr_recording: writing the scratch file");
      std::abort();
    }
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static ScratchFile scratch;
  const std::string& path = scratch.Write(data, size);
  try {
    sightline::formats::ImportAsrRecording(path);
  } catch (const sightline::formats::FormatError&) {
  }
  scratch.RemoveJournals();
  return 0;
}
