// replay_main.cpp: a main() for the fuzz targets without libFuzzer, so that
// any compiler (GCC included) can replay saved inputs as a regression test:
//   fuzz_replay_<target> FILE_OR_DIR...
// Directories are read one level deep, in name order; dotfiles (.gitkeep) are
// skipped. An input that breaks an invariant aborts, failing the test.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

static void run_one(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "replay: cannot read %s\n", p.c_str());
        std::exit(2);
    }
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "replay: %s (%zu bytes)\n", p.c_str(), bytes.size());
    // A copy of exactly `size` bytes on the heap, as libFuzzer gives it, so
    // that AddressSanitizer sees a read past the end.
    auto* buf = new std::uint8_t[bytes.size() ? bytes.size() : 1];
    std::copy(bytes.begin(), bytes.end(), buf);
    LLVMFuzzerTestOneInput(buf, bytes.size());
    delete[] buf;
}

int main(int argc, char** argv) {
    std::size_t count = 0;
    for (int a = 1; a < argc; ++a) {
        fs::path arg(argv[a]);
        std::error_code ec;
        if (fs::is_directory(arg, ec)) {
            std::vector<fs::path> files;
            for (auto& e : fs::directory_iterator(arg))
                if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
            std::sort(files.begin(), files.end());
            for (auto& f : files) run_one(f), ++count;
        } else if (fs::exists(arg, ec)) {
            run_one(arg), ++count;
        } // a missing folder (no regressions yet) is not an error
    }
    std::printf("replay: %zu inputs, no invariant broken\n", count);
    return 0;
}
