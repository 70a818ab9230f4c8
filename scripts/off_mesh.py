# Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
"""The OFF reader of the harness scripts (third_party_attacks.sh): a mesh's points and faces."""


def read_off(path):
    """Returns (points, faces) of the OFF file `path`: tuples of 3 floats, lists of indices.
    Comments (from '#' to the end of a line) are skipped; the edge count is not read."""
    with open(path) as f:
        words = " ".join(line.split("#")[0] for line in f).split()
    nv, nf = int(words[1]), int(words[2])
    points = [tuple(map(float, words[4 + 3 * i:7 + 3 * i])) for i in range(nv)]
    k, faces = 4 + 3 * nv, []
    for _ in range(nf):
        n = int(words[k])
        faces.append([int(w) for w in words[k + 1:k + 1 + n]])
        k += 1 + n
    return points, faces
