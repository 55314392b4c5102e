// Decode raw ASTC blocks with ARM's astcenc library: the independent
// reference for volscope's decoder (see scripts/astc-fixtures.py).
//   astc-ref ldr|srgb|hdr BX BY BZ W H D IN.blocks OUT.raw
// OUT is RGBA8 (ldr, srgb) or RGBA16F (hdr), x fastest, then y, then z.
#include "astcenc.h"
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 10) {
        std::fprintf(stderr, "usage: astc-ref ldr|srgb|hdr BX BY BZ W H D IN OUT\n");
        return 2;
    }
    astcenc_profile prof = ASTCENC_PRF_LDR;
    if (!std::strcmp(argv[1], "srgb")) prof = ASTCENC_PRF_LDR_SRGB;
    if (!std::strcmp(argv[1], "hdr")) prof = ASTCENC_PRF_HDR;
    unsigned bx = std::atoi(argv[2]), by = std::atoi(argv[3]), bz = std::atoi(argv[4]);
    unsigned w = std::atoi(argv[5]), h = std::atoi(argv[6]), d = std::atoi(argv[7]);
    astcenc_config cfg;
    if (astcenc_config_init(prof, bx, by, bz, ASTCENC_PRE_FAST, ASTCENC_FLG_DECOMPRESS_ONLY, &cfg) != ASTCENC_SUCCESS) {
        std::fprintf(stderr, "config_init failed\n");
        return 1;
    }
    astcenc_context* ctx;
    if (astcenc_context_alloc(&cfg, 1, &ctx) != ASTCENC_SUCCESS) {
        std::fprintf(stderr, "context_alloc failed\n");
        return 1;
    }
    FILE* f = std::fopen(argv[8], "rb");
    std::vector<uint8_t> blocks;
    int c;
    while ((c = std::fgetc(f)) != EOF) blocks.push_back((uint8_t)c);
    std::fclose(f);
    bool hdr = prof == ASTCENC_PRF_HDR;
    size_t texel = hdr ? 8 : 4;
    std::vector<uint8_t> out((size_t)w * h * d * texel);
    std::vector<void*> slices(d);
    for (unsigned z = 0; z < d; z++) slices[z] = out.data() + (size_t)z * w * h * texel;
    astcenc_image img;
    img.dim_x = w;
    img.dim_y = h;
    img.dim_z = d;
    img.data_type = hdr ? ASTCENC_TYPE_F16 : ASTCENC_TYPE_U8;
    img.data = slices.data();
    astcenc_swizzle sw{ASTCENC_SWZ_R, ASTCENC_SWZ_G, ASTCENC_SWZ_B, ASTCENC_SWZ_A};
    astcenc_error e = astcenc_decompress_image(ctx, blocks.data(), blocks.size(), &img, &sw, 0);
    if (e != ASTCENC_SUCCESS) {
        std::fprintf(stderr, "decompress failed: %s\n", astcenc_get_error_string(e));
        return 1;
    }
    f = std::fopen(argv[9], "wb");
    std::fwrite(out.data(), 1, out.size(), f);
    std::fclose(f);
    astcenc_context_free(ctx);
    return 0;
}
