"""Counts of a hex mesh made from its cells alone, without hexdual: the independent truth
the tests compare hexdual's numbers with (sheets and chords by their definitions, the
faces, edges and boundary of the cells, the boundary's Euler characteristic)."""

import numpy as np

FACES = [(0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2), (0, 3, 2, 1), (4, 5, 6, 7)]  # VTK hex faces
EDGES = [(0, 1), (3, 2), (4, 5), (7, 6), (0, 3), (1, 2), (4, 7), (5, 6), (0, 4), (1, 5), (3, 7), (2, 6)]


class UnionFind:
    def __init__(self, n):
        self.p = list(range(n))

    def find(self, a):
        while self.p[a] != a:
            self.p[a] = self.p[self.p[a]]
            a = self.p[a]
        return a

    def union(self, a, b):
        self.p[self.find(a)] = self.find(b)

    def classes(self):
        return len({self.find(a) for a in range(len(self.p))})


def python_sheets_chords(cells):
    """Sheets: classes of edges under 'opposite in a quad'; chords: classes of faces under
    'opposite in a hex' (the definitions, without hexdual)."""
    edge_id, face_id = {}, {}
    cells = [tuple(int(v) for v in c) for c in cells]
    for c in cells:
        for a, b in EDGES:
            edge_id.setdefault(frozenset((c[a], c[b])), len(edge_id))
        for f in FACES:
            face_id.setdefault(frozenset(c[i] for i in f), len(face_id))
    ue, uf = UnionFind(len(edge_id)), UnionFind(len(face_id))
    for c in cells:
        for f in FACES:
            e = [edge_id[frozenset((c[f[i]], c[f[(i + 1) % 4]]))] for i in range(4)]
            ue.union(e[0], e[2])
            ue.union(e[1], e[3])
        for k in range(3):
            uf.union(face_id[frozenset(c[i] for i in FACES[2 * k])], face_id[frozenset(c[i] for i in FACES[2 * k + 1])])
    return ue.classes(), uf.classes()


def boundary_euler(cells):
    count = {}
    for c in cells:
        for f in FACES:
            key = frozenset(int(c[i]) for i in f)
            count[key] = count.get(key, 0) + 1
    bfaces = [k for k, n in count.items() if n == 1]
    verts = set().union(*bfaces)
    edges = set()
    for c in cells:
        for f in FACES:
            if count[frozenset(int(c[i]) for i in f)] == 1:
                for i in range(4):
                    edges.add(frozenset((int(c[f[i]]), int(c[f[(i + 1) % 4]]))))
    return len(verts) - len(edges) + len(bfaces)


def entity_counts(cells):
    """Vertices used, faces, edges and boundary faces of the cells (faces and edges as
    sorted vertex tuples, counted with NumPy)."""
    cells = np.asarray(cells, dtype=np.int64)
    faces = np.sort(cells[:, FACES].reshape(-1, 4), axis=1)
    _, face_uses = np.unique(faces, axis=0, return_counts=True)
    edges = np.unique(np.sort(cells[:, EDGES].reshape(-1, 2), axis=1), axis=0)
    return {"vertices": len(np.unique(cells)), "faces": len(face_uses), "edges": len(edges),
            "boundary_faces": int((face_uses == 1).sum())}


def sheet_hex_counts(cells):
    """The number of hexes of each sheet (the hexes holding an edge of its class), sorted."""
    edge_id = {}
    cells = [tuple(int(v) for v in c) for c in cells]
    for c in cells:
        for a, b in EDGES:
            edge_id.setdefault(frozenset((c[a], c[b])), len(edge_id))
    ue = UnionFind(len(edge_id))
    for c in cells:
        for f in FACES:
            e = [edge_id[frozenset((c[f[i]], c[f[(i + 1) % 4]]))] for i in range(4)]
            ue.union(e[0], e[2])
            ue.union(e[1], e[3])
    hexes = {}
    for h, c in enumerate(cells):
        for a, b in EDGES:
            hexes.setdefault(ue.find(edge_id[frozenset((c[a], c[b]))]), set()).add(h)
    return sorted(len(s) for s in hexes.values())
