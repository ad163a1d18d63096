#include "vibroheap/dem/xdmf.hpp"

#include <sstream>

namespace vibroheap::dem {

namespace {

// Rows [0, count) of frame `frame` of a [frames × max × width] dataset, `columns` of its last axis
// from `first_column` (width 0: a 2-D [frames × max] dataset).
std::string slab(const SnapshotLayout& l, const std::string& dataset, std::size_t frame, std::size_t count, int width,
                 int first_column, int columns) {
  std::ostringstream s;
  const std::size_t frames = l.times.size();
  if (width == 0) {
    s << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << count << "\">"
      << "<DataItem Dimensions=\"3 2\" Format=\"XML\">" << frame << " 0 1 1 1 " << count << "</DataItem>"
      << "<DataItem Dimensions=\"" << frames << " " << l.max_grains << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
      << l.h5_name << ":" << dataset << "</DataItem></DataItem>";
  } else {
    s << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << count << (columns > 1 ? " " + std::to_string(columns) : "") << "\">"
      << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << frame << " 0 " << first_column << " 1 1 1 1 " << count << " "
      << columns << "</DataItem>"
      << "<DataItem Dimensions=\"" << frames << " " << l.max_grains << " " << width
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << l.h5_name << ":" << dataset << "</DataItem></DataItem>";
  }
  return s.str();
}

}  // namespace

std::string xdmf_text(const SnapshotLayout& l) {
  const int d = l.dimension, spin = d == 2 ? 0 : 3;
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n"
    << "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::string base = "/particles/grains/";
  for (std::size_t f = 0; f < l.times.size(); ++f) {
    const std::size_t n = l.counts[f];
    x << "   <Grid Name=\"frame_" << f << "\" GridType=\"Uniform\">\n    <Time Value=\"" << l.times[f] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"" << (d == 2 ? "XY" : "XYZ") << "\">" << slab(l, base + "position/value", f, n, d, 0, d)
      << "</Geometry>\n";
    const char* axes = "xyz";
    if (d == 3) {
      x << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"
        << slab(l, base + "velocity/value", f, n, 3, 0, 3) << "</Attribute>\n"
        << "    <Attribute Name=\"omega\" AttributeType=\"Vector\" Center=\"Node\">"
        << slab(l, base + "omega/value", f, n, spin, 0, spin) << "</Attribute>\n";
    } else {
      for (int a = 0; a < 2; ++a)
        x << "    <Attribute Name=\"v" << axes[a] << "\" AttributeType=\"Scalar\" Center=\"Node\">"
          << slab(l, base + "velocity/value", f, n, 2, a, 1) << "</Attribute>\n";
      x << "    <Attribute Name=\"omega\" AttributeType=\"Scalar\" Center=\"Node\">" << slab(l, base + "omega/value", f, n, 0, 0, 1)
        << "</Attribute>\n";
    }
    x << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">" << slab(l, base + "radius/value", f, n, 0, 0, 1)
      << "</Attribute>\n"
      << "    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">" << slab(l, base + "id/value", f, n, 0, 0, 1)
      << "</Attribute>\n   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x.str();
}

}  // namespace vibroheap::dem
