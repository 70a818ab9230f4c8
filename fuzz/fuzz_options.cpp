// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: the option parsing of the cgal_wm command (embed, detect, info). The input
// is split at NUL bytes into arguments after the verb chosen by its first byte. Arguments with
// a '/' are skipped, and the fuzzer runs in an empty directory, so no mesh is ever found and no
// file written: what runs is the parsing and checking of options, up to reading the first file.
// A crash, a sanitizer report, a hang or an exit status other than 0 (--help), 2 or 3 is a
// finding. Linked with the command's object file (fuzz/CMakeLists.txt).

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

// The command's main(), compiled under this name (fuzz/CMakeLists.txt).
int cgal_wm_main(int argc, char** argv);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 1) return 0;
  static const char* const verbs[] = {"embed", "detect", "info", "--version", "help", "frob"};
  std::vector<std::string> args{"cgal_wm", verbs[data[0] % 6]};
  std::string cur;
  for (std::size_t i = 1; i <= size; ++i) {
    if (i == size || data[i] == 0) {
      if (cur.find('/') == std::string::npos && cur != "-") args.push_back(cur);
      cur.clear();
    } else {
      cur += char(data[i]);
    }
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  const int status = cgal_wm_main(int(args.size()), argv.data());
  if (status != 0 && status != 2 && status != 3) std::abort();
  return 0;
}
