//! Tests of the brick tree and the residency decisions, on the CPU.
use super::*;

fn tree() -> BrickTree {
    // 300×80×70 in bricks of 16: levels down to 2×1×1 bricks.
    let mut dims = vec![[300u32, 80, 70]];
    while dims.last().unwrap().iter().any(|&n| n > 1) {
        let d = *dims.last().unwrap();
        dims.push(d.map(|n| (n / 2).max(1)));
    }
    BrickTree::new(&dims, 16, 8)
}

#[test]
fn the_tree_links_every_brick_to_one_parent_and_back() {
    let t = tree();
    assert_eq!(t.levels[0].grid, [19, 5, 5]);
    assert!(t.pinned_count() <= 8);
    for n in 0..t.count() {
        let (l, c) = t.locate(n);
        assert_eq!(t.node(l, c), n);
        if let Some(p) = t.parent(n) {
            assert!(t.children(p).contains(&n), "{n} not among {p}'s children");
        } else {
            assert_eq!(l, t.pinned());
        }
    }
    // Every non-pinned node is some node's child exactly once.
    let mut seen = vec![0; t.count()];
    for n in 0..t.count() {
        for k in t.children(n) {
            seen[k] += 1;
        }
    }
    let first = t.levels[t.pinned()].first as usize;
    assert!(seen[..first].iter().all(|&s| s == 1));
}

fn all_wanted(t: &BrickTree) -> Vec<Option<Want>> {
    let g = t.levels[0].grid;
    vec![
        Some(Want {
            level: 0,
            pixels: 1.0
        });
        (g[0] * g[1] * g[2]) as usize
    ]
}

#[test]
fn a_large_pool_converges_to_every_wanted_brick_at_level_0() {
    let t = tree();
    let wants = all_wanted(&t);
    let mut r = Residency::new(t.clone(), t.count());
    let first = r.update(&wants, 10);
    // The pinned level comes at once whatever the limit.
    assert!(first.loads.len() >= t.pinned_count());
    let mut frames = 1;
    while r.update(&wants, 10).pending > 0 {
        frames += 1;
        assert!(frames < 1000);
    }
    let pt = r.page_table();
    for (i, e) in pt.iter().enumerate().take(wants.len()) {
        assert_eq!(e >> 27, 0, "brick {i} not at level 0");
    }
    assert_eq!(
        r.update(&wants, 10).loads.len(),
        0,
        "a still view loads nothing"
    );
}

#[test]
fn a_small_pool_never_overflows_and_refines_the_largest_footprint_first() {
    let t = tree();
    let mut wants = all_wanted(&t);
    // Bricks near x = 0 cover more pixels.
    for (i, w) in wants.iter_mut().enumerate() {
        let x = (i as u32 % t.levels[0].grid[0]) as f32;
        w.as_mut().unwrap().pixels = 1.0 / (1.0 + x);
    }
    let cap = 60;
    let mut r = Residency::new(t.clone(), cap);
    for _ in 0..50 {
        let p = r.update(&wants, 7);
        assert!(r.resident() <= cap);
        assert!(p.target <= cap);
    }
    let p = r.update(&wants, 7);
    assert_eq!(p.pending, 0);
    assert!(p.coarser_than_wanted > 0);
    let pt = r.page_table();
    // Every brick resolves to something resident.
    assert!(pt.iter().all(|&e| e != NONE));
    let lvl = |x: u32| pt[t.node(0, [x, 2, 2])] >> 27;
    assert!(lvl(0) <= lvl(18), "near {} far {}", lvl(0), lvl(18));
    assert!(lvl(0) < t.pinned() as u32);
}

#[test]
fn unwanted_bricks_are_evicted_least_recently_wanted_first() {
    let t = tree();
    let g = t.levels[0].grid;
    let half = |left: bool| -> Vec<Option<Want>> {
        (0..(g[0] * g[1] * g[2]))
            .map(|i| {
                let x = i % g[0];
                ((x < g[0] / 2) == left).then_some(Want {
                    level: 0,
                    pixels: 1.0,
                })
            })
            .collect()
    };
    let cap = 400;
    let mut r = Residency::new(t.clone(), cap);
    let (left, right) = (half(true), half(false));
    while r.update(&left, 1000).pending > 0 {}
    let evicted_first = r.update(&right, 1000);
    assert!(evicted_first.evicted > 0);
    assert!(r.resident() <= cap);
    let pt = r.page_table();
    for (i, w) in right.iter().enumerate() {
        if w.is_some() {
            assert_eq!(pt[i] >> 27, 0);
        }
    }
    // Wanting nothing keeps the pinned level and loads nothing.
    let none = vec![None; right.len()];
    let p = r.update(&none, 1000);
    assert_eq!((p.loads.len(), p.target), (0, t.pinned_count()));
}

/// Levels of an xy-only pyramid with odd sizes, as OME-Zarr writers
/// make them: z never halves, and x goes 75 → 37 → 18.
fn xy_only() -> BrickTree {
    BrickTree::new(&[[75, 64, 20], [37, 32, 20], [18, 16, 20]], 8, 0)
}

#[test]
fn a_pyramid_of_other_factors_links_every_brick_to_one_parent_and_back() {
    let t = xy_only();
    assert_eq!(t.levels.len(), 3);
    let mut seen = vec![0; t.count()];
    for n in 0..t.count() {
        if let Some(p) = t.parent(n) {
            assert!(t.children(p).contains(&n), "{n} not among {p}'s children");
        }
        for k in t.children(n) {
            seen[k] += 1;
            assert_eq!(t.parent(k), Some(n));
        }
    }
    let first = t.levels[t.pinned()].first as usize;
    assert!(seen[..first].iter().all(|&s| s == 1), "{seen:?}");
    // A parent holds its child's first texel: brick 5 of level 0 along x
    // (texels 40..48) is in texel 19.7 of level 1, brick 2.
    let p = t.parent(t.node(0, [5, 0, 0])).unwrap();
    assert_eq!(t.locate(p), (1, [2, 0, 0]));
    // z is not coarsened, so the level's texels span 2 and 4 along x.
    assert!((t.scale(1) - 75.0 / 37.0).abs() < 1e-6, "{}", t.scale(1));
    assert!((t.scale(2) - 75.0 / 18.0).abs() < 1e-6);
    assert_eq!(tree().scale(3), 8.0);
}

#[test]
fn bricks_not_yet_arrived_stay_out_and_the_table_points_at_their_ancestors() {
    let t = xy_only();
    let wants = all_wanted(&t);
    let mut r = Residency::new(t.clone(), t.count());
    let pinned_first = t.levels[t.pinned()].first as usize;
    // Only the pinned level has arrived.
    let p = r.update_ready(&wants, usize::MAX, &|n| n >= pinned_first);
    assert_eq!(p.loads.len(), t.pinned_count());
    assert!(p.loads.iter().all(|&(n, _)| n >= pinned_first));
    assert!(!p.missing.is_empty());
    assert_eq!(p.pending, p.missing.len());
    // Parents are asked for before their children.
    let pos = |n: usize| p.missing.iter().position(|&m| m == n);
    for &m in &p.missing {
        if let Some(parent) = t.parent(m).filter(|&q| q < pinned_first) {
            assert!(pos(parent) < pos(m), "{parent} after {m}");
        }
    }
    let pt = r.page_table();
    assert!(pt[..pinned_first]
        .iter()
        .all(|&e| e >> 27 == t.pinned() as u32));
    let per = r.resident_per_level();
    assert_eq!(per.len(), 3);
    assert_eq!(per[2], (t.pinned_count(), t.pinned_count()));
    assert_eq!(per[0].0, 0);
    assert_eq!(per[0].1, t.levels[0].grid.iter().product::<u32>() as usize);
    // Once everything has arrived, every wanted brick is at level 0.
    while r.update(&wants, usize::MAX).pending > 0 {}
    assert!(r.page_table()[..wants.len()].iter().all(|&e| e >> 27 == 0));
}
