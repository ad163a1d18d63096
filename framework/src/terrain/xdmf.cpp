#include "vibroheap/terrain/xdmf.hpp"

#include <cstdio>

namespace vibroheap {

namespace {
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

std::string terrain_xdmf(const std::string& h5, const std::vector<TerrainXdmfSeries>& series) {
  std::string x = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  for (const TerrainXdmfSeries& s : series) {
    const std::string nx = std::to_string(s.nx), ny = std::to_string(s.ny), frames = std::to_string(s.times.size());
    x += "  <Grid Name=\"" + s.group.substr(s.group.rfind('/') + 1) + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      x += "   <Grid Name=\"frame " + std::to_string(k) + "\" GridType=\"Uniform\">\n";
      x += "    <Time Value=\"" + exact(s.times[k]) + "\"/>\n";
      x += "    <Topology TopologyType=\"2DRectMesh\" Dimensions=\"" + ny + " " + nx + "\"/>\n";
      x += "    <Geometry GeometryType=\"VXVY\">\n";
      x += "     <DataItem Dimensions=\"" + nx + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + h5 + ":" + s.group + "/x</DataItem>\n";
      x += "     <DataItem Dimensions=\"" + ny + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + h5 + ":" + s.group + "/y</DataItem>\n";
      x += "    </Geometry>\n";
      x += "    <Attribute Name=\"z\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      x += "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"" + ny + " " + nx + "\" Type=\"HyperSlab\">\n";
      x += "      <DataItem Dimensions=\"3 3\" Format=\"XML\">" + std::to_string(k) + " 0 0 1 1 1 1 " + ny + " " + nx + "</DataItem>\n";
      x += "      <DataItem Dimensions=\"" + frames + " " + ny + " " + nx + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + h5 +
           ":" + s.group + "/z</DataItem>\n";
      x += "     </DataItem>\n    </Attribute>\n";
      x += "    <Attribute Name=\"bedrock\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      x += "     <DataItem Dimensions=\"" + ny + " " + nx + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + h5 + ":" + s.group +
           "/bedrock</DataItem>\n    </Attribute>\n";
      x += "   </Grid>\n";
    }
    x += "  </Grid>\n";
  }
  x += " </Domain>\n</Xdmf>\n";
  return x;
}

}  // namespace vibroheap
