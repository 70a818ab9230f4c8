// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The record format: strict parsing, versions, and the MAC (HMAC-SHA-256 against RFC 4231).

#include <cgal_wm/internal/sha256.h>
#include <cgal_wm/record.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>
#include <string>

namespace {

std::string hex(const cgal_wm::internal::Sha256_digest& d)
{
  return cgal_wm::internal::to_hex(cgal_wm::internal::digest_bytes(d));
}

// A record as the embedder writes it for head.off (values of a real run, fewer marked vertices).
cgal_wm::Watermark_record sample_record()
{
  cgal_wm::Watermark_record r;
  r.vertices = 1487;
  r.faces = 2918;
  r.original_digest = 0x3c1f0f0a5e2b9d47ULL;
  r.largest_side = 17.414000000000001;
  r.diagonal = 24.134146682587139;
  r.pyramid_coarse_vertices = 23;
  r.level = 371;
  r.strength = 0.080000000000000002;
  r.threshold = 0.02;
  r.bits = 7;
  r.requested_bits = 250;
  r.rms = 0.0011408830433660981;
  r.max = 0.0040005904976232791;
  r.marked = {{1022, 0.63947123, 3}, {17, 0.70000000000000007, 3}, {400, 0.5, 1}};
  return r;
}

std::string text_of(const cgal_wm::Watermark_record& r)
{
  std::ostringstream os;
  cgal_wm::write_record(os, r);
  return os.str();
}

cgal_wm::Watermark_record parse(const std::string& text)
{
  std::istringstream is(text);
  return cgal_wm::read_record(is);
}

std::string replace_line(std::string text, const std::string& start, const std::string& line)
{
  const auto p = text.find("\n" + start) + 1;
  return text.replace(p, text.find('\n', p) - p, line);
}

} // namespace

TEST_CASE("SHA-256 and HMAC-SHA-256 match FIPS 180 and RFC 4231", "[record][mac]")
{
  using cgal_wm::internal::hmac_sha256;
  CHECK(hex(cgal_wm::internal::sha256("")) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(hex(cgal_wm::internal::sha256("abc")) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(hex(cgal_wm::internal::sha256(std::string(1000000, 'a'))) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // fed in pieces of every size around the 64-byte block: the digest of the whole
  std::string text(3000, '\0');
  for (std::size_t i = 0; i < text.size(); ++i) text[i] = char(i * 7 + 3);
  cgal_wm::internal::Sha256 pieces;
  const std::size_t sizes[] = {0, 1, 63, 64, 65, 127, 128, 200};
  for (std::size_t at = 0, k = 0; at < text.size(); ++k) {
    const std::size_t n = std::min(sizes[k % 8], text.size() - at);
    pieces.update(reinterpret_cast<const unsigned char*>(text.data()) + at, n);
    at += n;
  }
  CHECK(pieces.finish() == cgal_wm::internal::sha256(text));
  std::string key4;
  for (int i = 1; i <= 25; ++i) key4 += char(i);
  CHECK(hex(hmac_sha256(std::string(20, '\x0b'), "Hi There")) ==
        "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  CHECK(hex(hmac_sha256("Jefe", "what do ya want for nothing?")) ==
        "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  CHECK(hex(hmac_sha256(std::string(20, '\xaa'), std::string(50, '\xdd'))) ==
        "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  CHECK(hex(hmac_sha256(key4, std::string(50, '\xcd'))) ==
        "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
  CHECK(hex(hmac_sha256(std::string(131, '\xaa'), "Test Using Larger Than Block-Size Key - Hash Key First")) ==
        "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  CHECK(hex(hmac_sha256(std::string(131, '\xaa'),
                        "This is a test using a larger than block-size key and a larger than block-size data. The "
                        "key needs to be hashed before being used by the HMAC algorithm.")) ==
        "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

TEST_CASE("a signed record round-trips and any edit of a field is refused", "[record][mac]")
{
  auto r = sample_record();
  cgal_wm::sign_record(r, "owner key");
  const std::string text = text_of(r);
  CHECK(text.rfind("cgal_wm-record 2\n", 0) == 0);
  const auto back = parse(text);
  CHECK(back.mac == r.mac);
  CHECK(text_of(back) == text); // 17 digits: the MAC covers exactly what was read
  CHECK(cgal_wm::authenticate_record(back, "owner key") == cgal_wm::Record_authentication::authentic);
  CHECK_THROWS_WITH(cgal_wm::authenticate_record(back, "another key"), Catch::Contains("MAC does not match"));

  const std::pair<const char*, const char*> edits[] = {{"strength ", "strength 0.16"},
                                                       {"level ", "level 372"},
                                                       {"threshold ", "threshold 0.03"},
                                                       {"v 1022", "v 1023 0.63947123 3"},
                                                       {"v 400", "v 400 0.6 1"},
                                                       {"loop ", "loop open"},
                                                       {"original_digest ", "original_digest 3c1f0f0a5e2b9d48"}};
  for (const auto& e : edits) {
    INFO("edit: " << e.second);
    const auto edited = parse(replace_line(text, e.first, e.second));
    CHECK_THROWS_AS(cgal_wm::authenticate_record(edited, "owner key"), cgal_wm::Record_error);
  }
  // removing the MAC does not help: a version-2 record must carry one
  std::string stripped = replace_line(text, "mac ", "# no mac");
  CHECK_THROWS_WITH(cgal_wm::authenticate_record(parse(stripped), "owner key"), Catch::Contains("no MAC"));
}

TEST_CASE("version-1 records are still read, without a MAC to check", "[record]")
{
  auto r = sample_record();
  r.version = 1;
  const auto back = parse(text_of(r));
  CHECK(back.version == 1);
  CHECK(back.level == r.level);
  CHECK(cgal_wm::authenticate_record(back, "any key") == cgal_wm::Record_authentication::legacy);
  std::string v1_with_mac = text_of(r);
  v1_with_mac.insert(v1_with_mac.rfind("end\n"), "mac " + std::string(64, 'a') + "\n");
  CHECK_THROWS_AS(parse(v1_with_mac), cgal_wm::Record_error);
  CHECK_THROWS_WITH(parse("cgal_wm-record 3\nend\n"), Catch::Contains("version 3"));
}

TEST_CASE("the record reader is strict but skips comments and blank lines anywhere", "[record]")
{
  auto r = sample_record();
  cgal_wm::sign_record(r, "k");
  const std::string text = text_of(r);
  const auto commented = parse("# a comment\n\n   \n#another\n" + text + "\n# trailing comment\n");
  CHECK(commented.level == r.level);
  CHECK(cgal_wm::authenticate_record(commented, "k") == cgal_wm::Record_authentication::authentic);
  CHECK(parse(replace_line(text, "vertices", "vertices 1487\r")).vertices == 1487); // CRLF files

  const std::pair<const char*, const char*> bad[] = {
      {"vertices", "vertices 1487x"},         {"vertices", "vertices 1487 12"},   {"vertices", "vertices -1487"},
      {"marked", "marked 3abc"},              {"marked", "marked x"},             {"strength", "strength nan"},
      {"strength", "strength inf"},           {"strength", "strength 0x1p3"},     {"diagonal", "diagonal -1"},
      {"threshold", "threshold 2"},           {"v 17", "v 17 0.7 3 9"},           {"v 17", "v 17 0.7 4"},
      {"v 17", "v -17 0.7 3"},                {"v 17", "v 17 nan 3"},             {"level", "level 99999999999999999999"},
      {"original_digest", "original_digest 12"}, {"extractor", "extractor magic"}, {"message_hex", "message_hex zz"},
      {"rms", "rmsx 0.1"},                    {"faces", "vertices 1487"},         {"level", "level 5"},
      {"mac", "mac 00"}};
  for (const auto& b : bad) {
    INFO("line: " << b.second);
    CHECK_THROWS_AS(parse(replace_line(text, b.first, b.second)), cgal_wm::Record_error);
  }
  CHECK_THROWS_WITH(parse(text + "v 1 1 1\n"), Catch::Contains("after 'end'"));
  CHECK_THROWS_WITH(parse("# only a comment\n"), Catch::Contains("empty"));
  CHECK_THROWS_AS(parse(text.substr(0, text.size() / 2)), cgal_wm::Record_error);
}
