// Writes the VDB fixtures that OpenVDB's Python module cannot: double, int32 and mask
// grids, and a zip-compressed float grid (the Python writer always uses Blosc).
// Then reads each file back through OpenVDB and prints the reference values as one JSON
// array on stdout, in the layout of expected.json. Built and run by make_vdb_fixtures.py.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using namespace openvdb;

static std::string num(double v) {
    std::ostringstream o;
    o << std::setprecision(17) << v;
    return o.str();
}
static std::string coord(const Coord& c) {
    std::ostringstream o;
    o << "[" << c.x() << "," << c.y() << "," << c.z() << "]";
    return o.str();
}

/// Reference values for one scalar grid read back from `path`.
template <typename GridT>
static std::string describe(const std::string& path, const std::vector<Coord>& extra) {
    io::File file(path);
    file.open();
    GridBase::Ptr base = file.readGrid(file.beginName().gridName());
    file.close();
    auto grid = gridPtrCast<GridT>(base);
    std::ostringstream o;
    double mn = std::numeric_limits<double>::infinity(), mx = -mn, sum = 0;
    Index64 n = 0;
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        double v = double(*it);
        mn = std::min(mn, v);
        mx = std::max(mx, v);
        sum += v * double(it.getVoxelCount());
        n += it.getVoxelCount();
    }
    CoordBBox bb = grid->evalActiveVoxelBoundingBox();
    const math::Transform& xf = grid->transform();
    math::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    Vec3d vs = xf.voxelSize();
    o << "{\"file\":\"" << path << "\",\"reader\":\"OpenVDB C++ " << OPENVDB_LIBRARY_VERSION_STRING
      << "\",\"grids\":[{\"name\":\"" << grid->getName() << "\",\"type\":\"" << grid->type()
      << "\",\"value_type\":\"" << grid->valueType() << "\",\"class\":\""
      << GridBase::gridClassToString(grid->getGridClass()) << "\",\"saved_as_half\":"
      << (grid->saveFloatAsHalf() ? "true" : "false")
      << ",\"background\":" << num(double(grid->background()))
      << ",\"active_voxel_count\":" << grid->activeVoxelCount() << ",\"active_bbox\":["
      << coord(bb.min()) << "," << coord(bb.max()) << "],\"map_type\":\"" << xf.mapType()
      << "\",\"voxel_size\":[" << num(vs[0]) << "," << num(vs[1]) << "," << num(vs[2])
      << "],\"world_from_voxel\":[";
    for (int r = 0; r < 4; ++r) {
        o << (r ? "," : "") << "[";
        for (int c = 0; c < 4; ++c) o << (c ? "," : "") << num(m(c, r));
        o << "]";
    }
    o << "],\"stats\":{\"min\":" << num(mn) << ",\"max\":" << num(mx) << ",\"mean\":"
      << num(sum / double(n)) << "},\"probes\":[";
    std::vector<Coord> probes = {bb.min(), bb.max(), (bb.min() + bb.max()) >> 1};
    probes.insert(probes.end(), extra.begin(), extra.end());
    auto acc = grid->getConstAccessor();
    for (size_t i = 0; i < probes.size(); ++i) {
        o << (i ? "," : "") << "{\"ijk\":" << coord(probes[i])
          << ",\"value\":" << num(double(acc.getValue(probes[i])))
          << ",\"active\":" << (acc.isValueOn(probes[i]) ? "true" : "false") << "}";
    }
    o << "]}]}";
    return o.str();
}

template <typename GridT>
static void save(const std::string& path, typename GridT::Ptr grid, uint32_t compression) {
    io::File file(path);
    file.setCompression(compression);
    file.write({grid});
    file.close();
}

int main() {
    initialize();
    std::vector<std::string> out;

    // Each grid stays inside one 4096³ upper node (here the negative or the positive octant),
    // since every upper node costs 8 KiB of masks.

    // double: values no float can hold, an active tile, inactive voxels inside the bbox.
    {
        auto g = DoubleGrid::create(-1.25);
        g->setName("temperature");
        g->setTransform(math::Transform::createLinearTransform(0.25));
        g->transform().postTranslate(Vec3d(1, 2, 3));
        auto acc = g->getAccessor();
        for (int i = -6; i <= 6; ++i)
            for (int j = -6; j <= 6; ++j)
                for (int k = -6; k <= 6; ++k)
                    if (i * i + j * j + k * k <= 36)
                        acc.setValue(Coord(i - 20, j - 20, k - 20), (i + 2.0 * j - k) / 3.0 + 1e-9 * i);
        g->fill(CoordBBox(Coord(-8, -24, -24), Coord(-1, -17, -17)), 2.0 / 3.0, true);
        acc.setValueOff(Coord(-20, -20, -15), 5.5);
        acc.setValueOff(Coord(-19, -19, -19), 1e-12);
        save<DoubleGrid>("double.vdb", g, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
        out.push_back(describe<DoubleGrid>("double.vdb", {Coord(-20, -20, -15), Coord(-19, -19, -19), Coord(-4, -20, -20), Coord(-10, -20, -20)}));
    }
    // int32: an affine (rotated) transform, negative values, one value past float precision.
    {
        auto g = Int32Grid::create(7);
        g->setName("labels");
        math::Mat4d m = math::Mat4d::identity();
        m.setToRotation(math::Vec3d(0, 0, 1), M_PI / 6.0);
        m.preScale(Vec3d(0.5, 0.5, 2.0));
        m.setTranslation(Vec3d(10, -20, 30));
        g->setTransform(math::Transform::createLinearTransform(m));
        auto acc = g->getAccessor();
        for (int i = 0; i < 12; ++i)
            for (int j = 0; j < 12; ++j)
                for (int k = 4; k < 10; ++k)
                    if ((i + j + k) % 3 != 0) acc.setValue(Coord(i, j, k), i * 1000 + j * 10 - k);
        acc.setValue(Coord(11, 11, 9), 16777217);
        acc.setValueOff(Coord(5, 5, 5), -42);
        save<Int32Grid>("int32.vdb", g, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
        out.push_back(describe<Int32Grid>("int32.vdb", {Coord(5, 5, 5), Coord(11, 11, 9), Coord(3, 0, 6), Coord(0, 0, 4)}));
    }
    // mask: topology only.
    {
        auto g = MaskGrid::create(false);
        g->setName("region");
        g->fill(CoordBBox(Coord(8, 8, 8), Coord(15, 15, 15)), true, true);
        auto acc = g->getAccessor();
        for (int i = 0; i < 20; i += 3) acc.setValueOn(Coord(i, 2 * i % 17, 5));
        save<MaskGrid>("mask.vdb", g, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
        out.push_back(describe<MaskGrid>("mask.vdb", {Coord(9, 9, 9), Coord(3, 6, 5), Coord(4, 6, 5)}));
    }
    // A float level set with zip and active-mask compression, no Blosc.
    {
        auto g = tools::createLevelSetSphere<FloatGrid>(5.0f, Vec3f(-30.5f, -30.0f, -29.5f), 1.0f, 2.0f);
        g->setName("sphere_zip");
        // OpenVDB drops zip for level sets and fog volumes, so write this one unclassified.
        g->setGridClass(GRID_UNKNOWN);
        save<FloatGrid>("float_zip.vdb", g, io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK);
        out.push_back(describe<FloatGrid>("float_zip.vdb", {Coord(-30, -30, -30), Coord(-31, -30, -24), Coord(-30, -30, -36)}));
    }
    std::cout << "[";
    for (size_t i = 0; i < out.size(); ++i) std::cout << (i ? ",\n" : "") << out[i];
    std::cout << "]\n";
    return 0;
}
