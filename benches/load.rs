//! Load throughput from the page cache: a 256³ RGBA8 volume (64 MiB) as a
//! raw file, through the format registry. `cargo bench --bench load`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::path::Path;
use volscope::formats::{self, LoadOptions};

fn write_fixture(dir: &Path) -> std::path::PathBuf {
    let n = 256usize;
    let bytes: Vec<u8> = (0..n * n * n * 4).map(|i| (i * 31 % 251) as u8).collect();
    let p = dir.join("bench_256x256x256_uint8.raw");
    std::fs::write(&p, &bytes).expect("write fixture");
    p
}

fn bench_load(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = write_fixture(dir.path());
    let opts = LoadOptions {
        raw: Some(formats::RawLayout {
            dims: volscope::volume::Dims::new(256, 256, 256),
            sample_type: volscope::volume::SampleType::U8,
            channels: 4,
            big_endian: false,
        }),
        ..Default::default()
    };
    let mut g = c.benchmark_group("load_256_rgba8");
    g.throughput(Throughput::Bytes(256 * 256 * 256 * 4));
    g.sample_size(20);
    g.bench_function("raw", |b| {
        b.iter(|| formats::load(&p, &opts).expect("load"));
    });
    g.finish();
}

criterion_group!(benches, bench_load);
criterion_main!(benches);
