// Graphs over the dual with Boost.Graph.
//
//  * HexAdjacencyGraph: the hex adjacency (dual) graph as a zero-copy view of a HexMesh,
//    made a Boost graph by graph_traits (IncidenceGraph + VertexListGraph, undirected):
//    vertex = hex index, edge = interior face, seen from its source as the half-face
//    leaving the source. Boost algorithms (connected_components, breadth_first_search,
//    ...) run on it directly; vertex_index is the identity.
//  * SheetGraph: the sheet-intersection graph, a compressed_sparse_row_graph with sheets
//    as vertices and one edge per chord (a chord is where its two sheets cross), stored
//    in both directions so that it reads as undirected.
//  * hex_components and bfs_layers: the two algorithms refine/ needs (connected regions,
//    distance layers from a set of hexes for region growing).
#pragma once

#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/graph_traits.hpp>
#include <boost/graph/properties.hpp>
#include <boost/iterator/counting_iterator.hpp>
#include <boost/iterator/iterator_facade.hpp>
#include <boost/property_map/property_map.hpp>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/dual/dual.hpp"

namespace hexdual {

/// A Boost graph view of a mesh's hex adjacency. Holds a pointer: the mesh must outlive it.
class HexAdjacencyGraph {
 public:
  explicit HexAdjacencyGraph(const HexMesh& mesh) : mesh_(&mesh) {}
  [[nodiscard]] const HexMesh& mesh() const { return *mesh_; }

 private:
  const HexMesh* mesh_;
};

/// An edge of the hex graph: the interior half-face leaving its source hex.
struct HexGraphEdge {
  std::uint32_t half_face = kInvalidIndex;
  friend bool operator==(HexGraphEdge, HexGraphEdge) = default;
};

/// Iterates the interior half-faces of one hex (its out-edges).
class HexOutEdgeIterator
    : public boost::iterator_facade<HexOutEdgeIterator, HexGraphEdge, boost::forward_traversal_tag, HexGraphEdge> {
 public:
  HexOutEdgeIterator() = default;
  HexOutEdgeIterator(const HexMesh* m, std::uint32_t hf, std::uint32_t end) : mesh_(m), hf_(hf), end_(end) { skip(); }

 private:
  friend class boost::iterator_core_access;
  void skip() {
    while (hf_ < end_ && mesh_->is_boundary(HalfFaceId(hf_))) ++hf_;
  }
  [[nodiscard]] HexGraphEdge dereference() const { return {hf_}; }
  [[nodiscard]] bool equal(const HexOutEdgeIterator& o) const { return hf_ == o.hf_; }
  void increment() {
    ++hf_;
    skip();
  }
  const HexMesh* mesh_ = nullptr;
  std::uint32_t hf_ = 0, end_ = 0;
};

}  // namespace hexdual

namespace boost {

template <>
struct graph_traits<hexdual::HexAdjacencyGraph> {
  using vertex_descriptor = std::uint32_t;
  using edge_descriptor = hexdual::HexGraphEdge;
  using directed_category = undirected_tag;
  /// Two hexes may share more than one face (e.g. a ring of two hexes).
  using edge_parallel_category = allow_parallel_edge_tag;
  struct traversal_category : public virtual incidence_graph_tag, public virtual vertex_list_graph_tag {};
  using out_edge_iterator = hexdual::HexOutEdgeIterator;
  using vertex_iterator = counting_iterator<std::uint32_t>;
  using degree_size_type = std::size_t;
  using vertices_size_type = std::size_t;
  using edges_size_type = std::size_t;
  // Not an AdjacencyGraph, EdgeListGraph or BidirectionalGraph.
  using adjacency_iterator = void;
  using in_edge_iterator = void;
  using edge_iterator = void;
  static vertex_descriptor null_vertex() { return hexdual::kInvalidIndex; }
};

template <>
struct property_map<hexdual::HexAdjacencyGraph, vertex_index_t> {
  using type = typed_identity_property_map<std::uint32_t>;
  using const_type = type;
};

}  // namespace boost

namespace hexdual {

// The Boost graph interface of HexAdjacencyGraph (found by argument-dependent lookup).
inline std::uint32_t source(HexGraphEdge e, const HexAdjacencyGraph&) { return e.half_face / 6u; }
inline std::uint32_t target(HexGraphEdge e, const HexAdjacencyGraph& g) {
  return hex_of(g.mesh().opposite(HalfFaceId(e.half_face))).idx();
}
inline std::pair<HexOutEdgeIterator, HexOutEdgeIterator> out_edges(std::uint32_t h, const HexAdjacencyGraph& g) {
  return {HexOutEdgeIterator(&g.mesh(), 6 * h, 6 * h + 6), HexOutEdgeIterator(&g.mesh(), 6 * h + 6, 6 * h + 6)};
}
inline std::size_t out_degree(std::uint32_t h, const HexAdjacencyGraph& g) {
  std::size_t n = 0;
  for (int f = 0; f < 6; ++f) n += g.mesh().is_boundary(half_face(HexId(h), f)) ? 0 : 1;
  return n;
}
inline std::pair<boost::counting_iterator<std::uint32_t>, boost::counting_iterator<std::uint32_t>> vertices(
    const HexAdjacencyGraph& g) {
  return {boost::counting_iterator<std::uint32_t>(0u),
          boost::counting_iterator<std::uint32_t>(static_cast<std::uint32_t>(g.mesh().n_hexes()))};
}
inline std::size_t num_vertices(const HexAdjacencyGraph& g) { return g.mesh().n_hexes(); }
inline boost::typed_identity_property_map<std::uint32_t> get(boost::vertex_index_t, const HexAdjacencyGraph&) {
  return {};
}

/// The chord an edge of the sheet graph stands for.
struct SheetGraphEdge {
  std::uint32_t chord = kInvalidIndex;
};
/// Sheets as vertices (vertex i = SheetId(i)), chords as edges; each chord appears as
/// two directed edges (one for a chord on which a sheet meets itself: a self-loop).
using SheetGraph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, SheetGraphEdge,
                                                      boost::no_property, std::uint32_t, std::uint32_t>;

/// The sheet-intersection graph of a dual structure. O(sheets + chords log chords).
[[nodiscard]] SheetGraph sheet_intersection_graph(const DualStructure& d);

/// Connected components of the hex adjacency graph (boost::connected_components on the
/// view). component[h] in 0..count-1, numbered by lowest hex.
struct Components {
  std::size_t count = 0;
  std::vector<std::uint32_t> component;
};
[[nodiscard]] Components hex_components(const HexMesh& mesh);

/// Breadth-first distance layers from a set of seed hexes over face adjacency
/// (boost::breadth_first_search, all seeds at distance 0).
struct BfsLayers {
  /// Distance of each hex from the nearest seed, kInvalidIndex if unreachable.
  std::vector<std::uint32_t> distance;
  /// Reached hexes in BFS order, so ascending distance; layer k is
  /// order[offsets[k] .. offsets[k+1]).
  std::vector<HexId> order;
  std::vector<std::uint32_t> offsets;
  [[nodiscard]] std::size_t n_layers() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  [[nodiscard]] std::span<const HexId> layer(std::size_t k) const {
    return {order.data() + offsets[k], order.data() + offsets[k + 1]};
  }
};
/// Pre: seeds are valid hex ids (repeats allowed). Throws Error on an invalid seed.
[[nodiscard]] BfsLayers bfs_layers(const HexMesh& mesh, std::span<const HexId> seeds);

}  // namespace hexdual
