// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// The `--pyramid FILE` option of the embed, detect and fingerprint verbs: the original's
// pyramid is read from FILE when FILE exists, and otherwise built and then saved there. A file
// that exists is never rewritten (the user deletes it to rebuild).
#ifndef CGAL_WM_EXAMPLES_PYRAMID_OPTION_H
#define CGAL_WM_EXAMPLES_PYRAMID_OPTION_H

#include <cgal_wm/io.h>
#include <cgal_wm/pyramid_io.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <utility>

namespace cgal_wm_cli {

class Pyramid_option {
public:
  // `path` empty: no option. Made before the work starts, so that a path that cannot be
  // written fails in a moment rather than after the build.
  explicit Pyramid_option(std::string path)
      : path_(std::move(path)), read_(!path_.empty() && std::filesystem::exists(std::filesystem::path(path_)))
  {
    if (to_save()) cgal_wm::check_output_path(path_);
  }

  const std::string& path() const { return path_; }
  // FILE exists: the pyramid is read from it.
  bool read() const { return read_; }
  // FILE was named and does not exist: the pyramid is built and saved there.
  bool to_save() const { return !path_.empty() && !read_; }

  // `from_file(pyramid read from FILE)` when FILE is read, else `build()`.
  template <typename Kernel, typename FromFile, typename Build>
  auto make(FromFile from_file, Build build) const
  {
    return read_ ? from_file(cgal_wm::read_pyramid_file<Kernel>(path_)) : build();
  }

  // Saves `pyramid` (atomically) when it was built.
  template <typename Kernel>
  void save(const cgal_wm::Mesh_pyramid<Kernel>& pyramid) const
  {
    if (to_save()) cgal_wm::write_pyramid_file(path_, pyramid);
  }

  // The `pyramid_file` and `pyramid_read` members of a verb's JSON output; `used` false when
  // the run needed no pyramid (then none was read).
  void add_to(nlohmann::json& j, bool used = true) const
  {
    j["pyramid_file"] = path_.empty() ? nlohmann::json(nullptr) : nlohmann::json(path_);
    j["pyramid_read"] = read_ && used;
  }

private:
  std::string path_;
  bool read_;
};

} // namespace cgal_wm_cli

#endif // CGAL_WM_EXAMPLES_PYRAMID_OPTION_H
