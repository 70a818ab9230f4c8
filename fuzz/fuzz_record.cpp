// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: the record parser. A record that parses must write back to text that
// parses to the same record, and authenticating it must either succeed or throw Record_error.

#include <cgal_wm/record.h>

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  cgal_wm::Watermark_record r;
  try {
    r = cgal_wm::read_record(in);
  } catch (const cgal_wm::Record_error&) {
    return 0;
  }
  std::ostringstream once;
  cgal_wm::write_record(once, r);
  std::istringstream again(once.str());
  std::ostringstream twice;
  cgal_wm::write_record(twice, cgal_wm::read_record(again)); // must not throw
  if (once.str() != twice.str()) std::abort();
  try {
    cgal_wm::authenticate_record(r, "k");
  } catch (const cgal_wm::Record_error&) {
  }
  return 0;
}
