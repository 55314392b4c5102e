// The compute path's output image as rgba8unorm: composed before
// slice_compute.wgsl, one file per target format (a storage texture's
// format cannot be an override).
@group(1) @binding(0) var out_image: texture_storage_2d<rgba8unorm, write>;
