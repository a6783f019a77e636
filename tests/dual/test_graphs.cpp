// The Boost graph adaptor over HexMesh and the sheet-intersection graph, checked with
// Boost's own algorithms run directly on the adaptor.
#include <boost/graph/breadth_first_search.hpp>
#include <boost/graph/connected_components.hpp>
#include <boost/graph/graph_concepts.hpp>
#include <catch2/catch.hpp>

#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/graphs.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

BOOST_CONCEPT_ASSERT((boost::IncidenceGraphConcept<HexAdjacencyGraph>));
BOOST_CONCEPT_ASSERT((boost::VertexListGraphConcept<HexAdjacencyGraph>));

TEST_CASE("connected components of two disjoint grids", "[graphs]") {
  const fixtures::Cells a = fixtures::grid_cells(2, 3, 2);
  const fixtures::Cells b = fixtures::grid_cells(3, 1, 2, Vec3{10, 0, 0});
  const HexMesh m = fixtures::disjoint_union(a, b).mesh();
  const HexAdjacencyGraph g(m);
  std::vector<std::uint32_t> comp(m.n_hexes());
  const int n = boost::connected_components(g, boost::make_iterator_property_map(comp.begin(), get(boost::vertex_index, g)));
  CHECK(n == 2);
  for (std::size_t h = 0; h < m.n_hexes(); ++h) CHECK(comp[h] == (h < a.cells.size() ? comp[0] : comp.back()));
  const Components c = hex_components(m);
  CHECK(c.count == 2);
  CHECK(c.component.front() == 0);
  CHECK(c.component.back() == 1);
}

TEST_CASE("out-edges are the interior faces", "[graphs]") {
  const HexMesh m = fixtures::grid(3, 3, 3);
  const HexAdjacencyGraph g(m);
  CHECK(out_degree(13, g) == 6);  // the centre
  CHECK(out_degree(0, g) == 3);   // a corner
  std::size_t arcs = 0;
  for (auto [v, vend] = vertices(g); v != vend; ++v)
    for (auto [e, eend] = out_edges(*v, g); e != eend; ++e) {
      CHECK(source(*e, g) == *v);
      CHECK(target(*e, g) != *v);
      ++arcs;
    }
  CHECK(arcs == 2 * (m.n_faces() - m.n_boundary_faces()));
}

namespace {
struct DistanceRecorder : boost::default_bfs_visitor {
  std::vector<std::uint32_t>* d;
  void tree_edge(HexGraphEdge e, const HexAdjacencyGraph& g) const { (*d)[target(e, g)] = (*d)[source(e, g)] + 1; }
};
}  // namespace

TEST_CASE("BFS layers from a corner hex are Manhattan distances", "[graphs]") {
  const int nx = 3, ny = 4, nz = 5;
  const HexMesh m = fixtures::grid(nx, ny, nz);
  const HexAdjacencyGraph g(m);
  std::vector<std::uint32_t> dist(m.n_hexes(), 0);
  boost::breadth_first_search(g, 0u, boost::visitor(DistanceRecorder{{}, &dist}));
  const BfsLayers layers = bfs_layers(m, std::vector<HexId>{HexId(0)});
  REQUIRE(layers.n_layers() == static_cast<std::size_t>(nx + ny + nz - 2));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t h = static_cast<std::size_t>(i + nx * (j + ny * k));
        CHECK(dist[h] == static_cast<std::uint32_t>(i + j + k));
        CHECK(layers.distance[h] == static_cast<std::uint32_t>(i + j + k));
      }
  for (std::size_t l = 0; l < layers.n_layers(); ++l)
    for (HexId h : layers.layer(l)) CHECK(layers.distance[h.idx()] == l);
  // Two seeds at opposite corners: the nearer one wins.
  const auto far = static_cast<std::uint32_t>(m.n_hexes() - 1);
  const BfsLayers two = bfs_layers(m, std::vector<HexId>{HexId(0), HexId(far), HexId(0)});
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t h = static_cast<std::size_t>(i + nx * (j + ny * k));
        CHECK(two.distance[h] == static_cast<std::uint32_t>(std::min(i + j + k, (nx - 1 - i) + (ny - 1 - j) + (nz - 1 - k))));
      }
  CHECK(two.layer(0).size() == 2);
  CHECK_THROWS_AS(bfs_layers(m, std::vector<HexId>{HexId(999)}), Error);
  CHECK(bfs_layers(m, {}).n_layers() == 0);
}

TEST_CASE("sheet-intersection graph of a grid", "[graphs]") {
  const int nx = 2, ny = 3, nz = 4;
  const HexMesh m = fixtures::grid(nx, ny, nz);
  const DualStructure d = compute_dual(m);
  const SheetGraph sg = sheet_intersection_graph(d);
  CHECK(num_vertices(sg) == d.n_sheets());
  CHECK(num_edges(sg) == 2 * d.n_chords());
  // A sheet normal to x meets every sheet normal to y and z once: one chord each.
  const int dims[3] = {nx, ny, nz};
  for (int a = 0; a < 3; ++a) {
    const SheetId s = d.sheet_of(HexId(0), a);
    CHECK(out_degree(s.idx(), sg) == static_cast<std::size_t>(dims[(a + 1) % 3] + dims[(a + 2) % 3]));
    for (auto [e, eend] = out_edges(s.idx(), sg); e != eend; ++e) {
      const Chord& c = d.chord(ChordId(sg[*e].chord));
      CHECK((c.sheets[0] == s || c.sheets[1] == s));
      CHECK(target(*e, sg) != s.idx());
    }
  }
  // The twisted ring's self-intersecting sheet meets itself along the closed chord: a loop.
  const DualStructure t = compute_dual(fixtures::twisted_ring(4, 1).mesh());
  const SheetGraph tg = sheet_intersection_graph(t);
  std::size_t loops = 0;
  for (std::uint32_t v = 0; v < num_vertices(tg); ++v)
    for (auto [e, eend] = out_edges(v, tg); e != eend; ++e) loops += target(*e, tg) == v ? 1 : 0;
  CHECK(loops == 1);
}
