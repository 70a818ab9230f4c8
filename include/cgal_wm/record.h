// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RECORD_H
#define CGAL_WM_RECORD_H

/// \file record.h
/// The embedding record: everything detection needs, except the key. It is a small, versioned
/// text file; docs/record-format.md describes every line. The type is in watermark_record.h,
/// the text parsing in internal/record_text.h.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/parse_number.h>
#include <cgal_wm/internal/record_text.h>
#include <cgal_wm/random.h>
#include <cgal_wm/watermark_record.h>

#include <CGAL/assertions.h>

#include <cstdint>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <string>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// Writes `r` in the text format of docs/record-format.md (doubles with 17 significant digits),
/// with its `mac` line when `r.mac` is set (see `sign_record()`).
inline void write_record(std::ostream& os, const Watermark_record& r)
{
  os << internal::record_body(r);
  if (!r.mac.empty()) os << "mac " << r.mac << "\n";
  os << "end\n";
}

/// \ingroup cgal_wm_watermark
/// Sets `r.mac` to the HMAC-SHA-256 of the record's fields under a key derived from the
/// owner's `key` (the key the watermark was embedded with), and `r.version` to the current
/// version. Call it last: any later change of a field invalidates the MAC.
/// \pre `key` is not empty
inline void sign_record(Watermark_record& r, const std::string& key)
{
  CGAL_precondition(!key.empty());
  r.version = Watermark_record::current_version;
  r.mac = internal::record_mac_hex(r, key);
}

/// \ingroup cgal_wm_watermark
/// What `authenticate_record()` could establish.
enum class Record_authentication {
  authentic, ///< the MAC matches: the fields are those written by the key's owner
  legacy     ///< a version-1 record, which has no MAC: nothing could be checked
};

/// \ingroup cgal_wm_watermark
/// Checks the MAC of a record read with `read_record()` against the owner's `key`.
/// \throws Record_error if a current-version record has no MAC or a MAC that does not match:
///   the record was altered, or `key` is not the key it was written with.
inline Record_authentication authenticate_record(const Watermark_record& r, const std::string& key)
{
  if (r.version < 2) return Record_authentication::legacy;
  if (r.mac.empty()) throw Record_error("cgal_wm: the watermark record carries no MAC");
  const std::string expected = internal::record_mac_hex(r, key);
  unsigned char diff = expected.size() == r.mac.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size() && i < r.mac.size(); ++i) diff |= (expected[i] ^ r.mac[i]);
  if (diff)
    throw Record_error("cgal_wm: the watermark record's MAC does not match: the record was altered, or it was "
                       "written with another key");
  return Record_authentication::authentic;
}

/// \ingroup cgal_wm_watermark
/// Reads a record written by `write_record()`, of version 1 or 2. Blank lines and lines
/// starting with `#` are skipped anywhere, also before the format line. The MAC, if any, is
/// read into `mac` but not checked: call `authenticate_record()` for that.
/// \throws Record_error naming the line or field for anything malformed (a number with
///   trailing text, a duplicate or unknown field, text after `end`), inconsistent, or of an
///   unsupported version.
inline Watermark_record read_record(std::istream& is)
{
  Watermark_record r;
  std::string line;
  std::size_t lineno = 0;
  for (;;) {
    if (!std::getline(is, line)) throw Record_error("cgal_wm: the watermark record is empty");
    ++lineno;
    if (!internal::is_blank_or_comment(line)) break;
  }
  {
    std::istringstream ls(line);
    std::string magic, version, extra;
    std::uint64_t v = 0;
    if (!(ls >> magic >> version) || magic != "cgal_wm-record" || (ls >> extra) ||
        !internal::parse_unsigned(version, v, 1000000))
      throw Record_error("cgal_wm: watermark record, line " + std::to_string(lineno) + ": not a cgal_wm watermark record");
    if (v < 1 || v > std::uint64_t(Watermark_record::current_version))
      throw Record_error("cgal_wm: watermark record version " + std::to_string(v) +
                         " is not supported (this library reads versions 1 to " +
                         std::to_string(Watermark_record::current_version) + ")");
    r.version = int(v);
  }
  std::map<std::string, std::string> kv;
  internal::read_record_lines(is, lineno, r, kv);
  if (r.version < 2 && kv.count("mac")) throw Record_error("cgal_wm: watermark record: a version-1 record has no 'mac'");
  const internal::Record_fields fields(kv);
  internal::read_record_fields(fields, r);
  internal::check_record(fields, r);
  return r;
}

} // namespace cgal_wm

#endif // CGAL_WM_RECORD_H
