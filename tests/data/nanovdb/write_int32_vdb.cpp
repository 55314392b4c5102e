// Writes one OpenVDB Int32 grid ("labels") to argv[1]; Debian's python3-openvdb has no
// Int32Grid, so make_nanovdb_fixtures.sh builds this against libopenvdb-dev instead.
// The grid holds blocky labels, an active lower-node tile, values that float32 cannot
// hold exactly (2^24 + 1 and INT32_MIN) and a scaled, translated transform.
#include <openvdb/openvdb.h>
#include <climits>

int main(int argc, char** argv)
{
    if (argc != 2) return 2;
    openvdb::initialize();
    auto grid = openvdb::Int32Grid::create(-7);
    grid->setName("labels");
    auto acc = grid->getAccessor();
    for (int z = -4; z < 20; ++z)
        for (int y = 0; y < 24; ++y)
            for (int x = 3; x < 27; ++x)
                if ((x + 2 * y + 3 * z) % 4 != 0)
                    acc.setValue(openvdb::Coord(x, y, z), (x / 4) + 6 * (y / 4) + 36 * ((z + 4) / 4) - 100);
    acc.setValue(openvdb::Coord(26, 23, 19), 16777217);
    acc.setValue(openvdb::Coord(3, 0, -4), INT_MIN);
    acc.setValueOff(openvdb::Coord(4, 0, -4), 123456789);
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(32, 8, 8), openvdb::Coord(39, 15, 15)), 42, true);
    auto xform = openvdb::math::Transform::createLinearTransform(2.0);
    xform->postTranslate(openvdb::Vec3d(10.0, -5.0, 3.0));
    grid->setTransform(xform);
    openvdb::io::File(argv[1]).write({grid});
    return 0;
}
