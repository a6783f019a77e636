// The sheet-intersection graph and the Boost algorithms on the hex adjacency view.
#include "hexdual/dual/graphs.hpp"

#include <boost/graph/breadth_first_search.hpp>
#include <boost/graph/connected_components.hpp>
#include <boost/graph/visitors.hpp>
#include <string>

#include "hexdual/core/error.hpp"

namespace hexdual {

SheetGraph sheet_intersection_graph(const DualStructure& d) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  std::vector<SheetGraphEdge> props;
  edges.reserve(2 * d.n_chords());
  props.reserve(2 * d.n_chords());
  for (std::uint32_t c = 0; c < d.n_chords(); ++c) {
    const auto& s = d.chord(ChordId(c)).sheets;
    edges.emplace_back(s[0].idx(), s[1].idx());
    props.push_back({c});
    if (s[0] != s[1]) {
      edges.emplace_back(s[1].idx(), s[0].idx());
      props.push_back({c});
    }
  }
  return SheetGraph(boost::edges_are_unsorted_multi_pass, edges.begin(), edges.end(), props.begin(),
                    static_cast<std::uint32_t>(d.n_sheets()));
}

Components hex_components(const HexMesh& mesh) {
  const HexAdjacencyGraph g(mesh);
  Components r;
  r.component.assign(mesh.n_hexes(), 0);
  r.count = static_cast<std::size_t>(boost::connected_components(
      g, boost::make_iterator_property_map(r.component.begin(), get(boost::vertex_index, g))));
  return r;
}

namespace {

/// Records each discovered hex's distance (parent's + 1) and the discovery order.
class LayerRecorder : public boost::default_bfs_visitor {
 public:
  explicit LayerRecorder(BfsLayers* out) : out_(out) {}
  void discover_vertex(std::uint32_t v, const HexAdjacencyGraph&) const { out_->order.push_back(HexId(v)); }
  void tree_edge(HexGraphEdge e, const HexAdjacencyGraph& g) const {
    out_->distance[target(e, g)] = out_->distance[source(e, g)] + 1;
  }

 private:
  BfsLayers* out_;
};

}  // namespace

BfsLayers bfs_layers(const HexMesh& mesh, std::span<const HexId> seeds) {
  const HexAdjacencyGraph g(mesh);
  BfsLayers r;
  r.distance.assign(mesh.n_hexes(), kInvalidIndex);
  std::vector<std::uint32_t> sources;
  for (HexId h : seeds) {
    if (h.idx() >= mesh.n_hexes()) throw Error("bfs_layers: seed hex " + std::to_string(h.idx()) + " does not exist");
    if (r.distance[h.idx()] == 0) continue;  // repeated seed
    r.distance[h.idx()] = 0;
    sources.push_back(h.idx());
  }
  if (sources.empty()) return r;
  std::vector<boost::default_color_type> color(mesh.n_hexes(), boost::white_color);
  boost::queue<std::uint32_t> queue;
  boost::breadth_first_search(g, sources.begin(), sources.end(), queue, LayerRecorder(&r),
                              boost::make_iterator_property_map(color.begin(), get(boost::vertex_index, g)));
  // Discovery order is by distance: cut it into layers.
  r.offsets.push_back(0);
  for (std::size_t i = 0; i < r.order.size(); ++i)
    if (i > 0 && r.distance[r.order[i].idx()] != r.distance[r.order[i - 1].idx()])
      r.offsets.push_back(static_cast<std::uint32_t>(i));
  r.offsets.push_back(static_cast<std::uint32_t>(r.order.size()));
  return r;
}

}  // namespace hexdual
