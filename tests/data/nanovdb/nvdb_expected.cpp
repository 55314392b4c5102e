// Reference values for the NanoVDB fixtures, read through NanoVDB's own headers
// (Debian libnanovdb-dev) so that they do not come from the reader under test.
//
// Usage: nvdb_expected NAME=PATH... > expected.json
// NAME is the fixture's file name in this folder, PATH the .nvdb to read (for a
// fixture stored gzip'd, the file before compression).
//
// For each grid: name, type, class, version, active voxel count, index bbox, voxel
// size, the index-to-world matrix (measured through applyMap), background, then a
// dense scan of the index bbox through a ReadAccessor: active-voxel min/max/mean
// (the magnitude for vectors), probes, and an FNV-1a 64 hash of every voxel's value
// as little-endian float32 (x fastest, then y, then z; vector channels interleaved;
// int32 cast to float).
#define NANOVDB_USE_ZIP 1
#define NANOVDB_USE_BLOSC 1
#include <nanovdb/util/IO.h>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

static void num(double v) { std::printf("%.17g", v); }
static void flt(float v) { std::printf("%.9g", double(v)); }
static void coord(const nanovdb::Coord& c) { std::printf("[%d,%d,%d]", c[0], c[1], c[2]); }

struct Hash {
    uint64_t h = 1469598103934665603ull;
    void add(float f)
    {
        uint32_t u;
        std::memcpy(&u, &f, 4);
        for (int i = 0; i < 4; ++i) {
            h ^= (u >> (8 * i)) & 0xffu;
            h *= 1099511628211ull;
        }
    }
};

template<typename V> static void put(const V& v) { flt(float(v)); }
static void put(const nanovdb::Vec3f& v) { std::printf("["); flt(v[0]); std::printf(","); flt(v[1]); std::printf(","); flt(v[2]); std::printf("]"); }
template<typename V> static double mag(const V& v) { return double(v); }
static double mag(const nanovdb::Vec3f& v) { return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]); }
template<typename V> static void hash(Hash& h, const V& v) { h.add(float(v)); }
static void hash(Hash& h, const nanovdb::Vec3f& v) { h.add(v[0]); h.add(v[1]); h.add(v[2]); }

template<typename BuildT>
static void dump(const nanovdb::NanoGrid<BuildT>* grid)
{
    auto acc = grid->getAccessor();
    const auto bb = grid->indexBBox();
    std::printf(",\"background\":");
    put(grid->tree().background());
    if (bb.empty()) {
        std::printf(",\"empty\":true");
        return;
    }
    double mn = std::numeric_limits<double>::infinity(), mx = -mn, sum = 0;
    uint64_t n = 0;
    nanovdb::Coord amin, amax;
    Hash h;
    for (int k = bb.min()[2]; k <= bb.max()[2]; ++k)
        for (int j = bb.min()[1]; j <= bb.max()[1]; ++j)
            for (int i = bb.min()[0]; i <= bb.max()[0]; ++i) {
                const nanovdb::Coord c(i, j, k);
                const auto v = acc.getValue(c);
                hash(h, v);
                if (!acc.isActive(c)) continue;
                const double m = mag(v);
                if (m < mn) { mn = m; amin = c; }
                if (m > mx) { mx = m; amax = c; }
                sum += m;
                ++n;
            }
    std::printf(",\"dense_fnv1a64\":\"%016llx\"", (unsigned long long)h.h);
    std::printf(",\"stats\":{\"scan\":\"dense scan of index bbox, active voxels\",\"active\":%llu", (unsigned long long)n);
    if (n) {
        std::printf(",\"min\":"); num(mn);
        std::printf(",\"max\":"); num(mx);
        std::printf(",\"mean\":"); num(sum / double(n));
        std::printf(",\"argmin\":"); coord(amin);
        std::printf(",\"argmax\":"); coord(amax);
    }
    std::printf("}");
    std::vector<nanovdb::Coord> probes;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            for (int c = 0; c < 3; ++c) {
                auto at = [&](int axis, int t) { return bb.min()[axis] + int((int64_t(bb.max()[axis]) - bb.min()[axis]) * t / 2); };
                probes.emplace_back(at(0, a), at(1, b), at(2, c));
            }
    if (n) { probes.push_back(amin); probes.push_back(amax); }
    probes.push_back(bb.max().offsetBy(9));
    std::printf(",\"probes\":[");
    for (size_t p = 0; p < probes.size(); ++p) {
        std::printf("%s{\"ijk\":", p ? "," : "");
        coord(probes[p]);
        std::printf(",\"value\":");
        put(acc.getValue(probes[p]));
        std::printf(",\"active\":%s}", acc.isActive(probes[p]) ? "true" : "false");
    }
    std::printf("]");
}

int main(int argc, char** argv)
{
    std::printf("{\"reader\":\"NanoVDB %d.%d.%d headers (libnanovdb-dev) through nvdb_expected.cpp\",\"files\":[",
                NANOVDB_MAJOR_VERSION_NUMBER, NANOVDB_MINOR_VERSION_NUMBER, NANOVDB_PATCH_VERSION_NUMBER);
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        const auto eq = arg.find('=');
        const std::string name = arg.substr(0, eq), path = arg.substr(eq + 1);
        auto handles = nanovdb::io::readGrids<nanovdb::HostBuffer>(path);
        auto meta = nanovdb::io::readGridMetaData(path);
        std::printf("%s{\"file\":\"%s\",\"grids\":[", a > 1 ? "," : "", name.c_str());
        for (size_t g = 0; g < handles.size(); ++g) {
            const auto* md = handles[g].gridMetaData();
            const auto* gd = reinterpret_cast<const nanovdb::GridData*>(handles[g].data());
            std::printf("%s{\"name\":\"%s\",\"type\":\"%s\",\"class\":\"%s\",\"codec\":\"%s\",\"version\":\"%u.%u.%u\",\"active_voxel_count\":%llu",
                        g ? "," : "", md->shortGridName(), nanovdb::toStr(md->gridType()), nanovdb::toStr(md->gridClass()),
                        nanovdb::io::toStr(meta[g].codec), md->version().getMajor(), md->version().getMinor(), md->version().getPatch(),
                        (unsigned long long)md->activeVoxelCount());
            const auto ib = md->indexBBox();
            if (!ib.empty()) {
                std::printf(",\"index_bbox\":[");
                coord(ib.min());
                std::printf(",");
                coord(ib.max());
                std::printf("]");
            }
            const auto vs = md->voxelSize();
            std::printf(",\"voxel_size\":[");
            num(vs[0]); std::printf(","); num(vs[1]); std::printf(","); num(vs[2]);
            std::printf("]");
            auto W = [&](double x, double y, double z) { return gd->applyMap(nanovdb::Vec3d(x, y, z)); };
            const auto o = W(0, 0, 0), ex = W(1, 0, 0), ey = W(0, 1, 0), ez = W(0, 0, 1);
            std::printf(",\"world_from_index\":[");
            for (int r = 0; r < 3; ++r) {
                std::printf("%s[", r ? "," : "");
                num(ex[r] - o[r]); std::printf(","); num(ey[r] - o[r]); std::printf(","); num(ez[r] - o[r]); std::printf(","); num(o[r]);
                std::printf("]");
            }
            std::printf(",[0,0,0,1]]");
            if (auto p = handles[g].grid<float>()) dump(p);
            else if (auto p = handles[g].grid<int32_t>()) dump(p);
            else if (auto p = handles[g].grid<nanovdb::Vec3f>()) dump(p);
            else if (auto p = handles[g].grid<nanovdb::Fp4>()) dump(p);
            else if (auto p = handles[g].grid<nanovdb::Fp8>()) dump(p);
            else if (auto p = handles[g].grid<nanovdb::Fp16>()) dump(p);
            else if (auto p = handles[g].grid<nanovdb::FpN>()) dump(p);
            else if (auto p = handles[g].grid<double>()) dump(p);
            else std::printf(",\"refused\":true");
            std::printf("}");
        }
        std::printf("]}");
    }
    std::printf("]}\n");
    return 0;
}
