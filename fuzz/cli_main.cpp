// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// main() of the sanitized cgal_wm command (fuzz/CMakeLists.txt): the command's object file is
// shared with fuzz_options, so its own main() is named cgal_wm_main there.

int cgal_wm_main(int argc, char** argv);

int main(int argc, char** argv) { return cgal_wm_main(argc, argv); }
