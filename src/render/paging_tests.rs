use super::*;
use crate::volume::Dims;

#[test]
fn page_entries_hold_the_slot_position_in_the_pool_grid() {
    let slots = [7, 5, 3];
    let none = crate::render::residency::NONE;
    let e = gpu_page_table(
        &[0, 3 << 27 | 6, 2 << 27 | (7 * 5 * 2 + 7 * 4 + 3), none],
        slots,
    );
    assert_eq!(e[0], 0);
    assert_eq!(e[1], 3 << 27 | 6);
    assert_eq!(e[2], 2 << 27 | 2 << 18 | 4 << 9 | 3);
    assert_eq!(e[3], none);
    // The largest pool keeps positions within 9 bits an axis.
    let d = Dims::new(4096, 4096, 4096);
    let cfg = StreamConfig {
        budget: 1 << 40,
        brick: 4,
        force: false,
    };
    let p = PageLayout::plan(d, 1, cfg, 16384, false).unwrap();
    assert!(p.slots.iter().all(|&s| s <= SLOT_AXIS_MAX), "{:?}", p.slots);
}

#[test]
fn budgets_parse_with_units() {
    assert_eq!(parse_bytes("64K"), Some(65536));
    assert_eq!(parse_bytes("1.5m"), Some(1572864));
    assert_eq!(parse_bytes("2G"), Some(2 << 30));
    assert_eq!(parse_bytes("1000"), Some(1000));
    assert_eq!(parse_bytes("-3M"), None);
    assert_eq!(parse_bytes("lots"), None);
}

#[test]
fn the_pool_stays_within_the_budget_and_the_texture_limit() {
    let d = Dims::new(300, 80, 70);
    let cfg = StreamConfig {
        budget: 1 << 20,
        brick: 16,
        force: false,
    };
    let p = PageLayout::plan(d, 1, cfg, 64, false).unwrap();
    assert!(p.capacity() as u64 * cfg.slot_bytes(1) <= cfg.budget);
    assert!(p.pool_texels().iter().all(|&t| t <= 64));
    assert!(p.tree.pinned_count() <= p.capacity() / 4);
    let tiny = StreamConfig {
        budget: 10_000,
        brick: 16,
        force: false,
    };
    let e = PageLayout::plan(d, 1, tiny, 4096, false).unwrap_err();
    assert!(e.contains("holds 2 bricks"), "{e}");
}
