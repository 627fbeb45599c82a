//! Measurements of buildings: branch counts, rooms, corridor cells, depth from the base.

use super::grid::{GridMap, DIRS};

/// Whether a free cell is corridor (no free quadrant) rather than open space.
pub fn is_corridor_cell(map: &GridMap, c: i64, r: i64) -> bool {
    map.is_free(c, r) && !map.has_free_quadrant(c, r)
}

/// Branches of the corridor graph: the edges of the graph whose nodes are the
/// junctions (3+ corridor neighbours) and dead ends (1) of the corridor cells.
/// A corridor cell next to open space counts that side as a neighbour, so a
/// corridor that ends in a room ends at a node. A cycle with no node is 1 branch.
pub fn branch_count(map: &GridMap) -> usize {
    let corridor: Vec<(i64, i64)> = map
        .free_cells()
        .into_iter()
        .map(|(c, r)| (c as i64, r as i64))
        .filter(|&(c, r)| is_corridor_cell(map, c, r))
        .collect();
    let w = map.width();
    let idx = |c: i64, r: i64| r as usize * w + c as usize;
    let is_node = |c: i64, r: i64| map.free_degree(c, r) != 2;
    let mut visited = vec![false; w * map.height()];
    let mut ends = 0; // edge ends seen from nodes; each edge has two
    for &(c, r) in &corridor {
        if !is_node(c, r) {
            continue;
        }
        for (dc, dr) in DIRS {
            let (mut pc, mut pr, mut nc, mut nr) = (c, r, c + dc, r + dr);
            if !is_corridor_cell(map, nc, nr) {
                continue;
            }
            ends += 1;
            while !is_node(nc, nr) {
                visited[idx(nc, nr)] = true;
                let next = DIRS
                    .iter()
                    .map(|&(ddc, ddr)| (nc + ddc, nr + ddr))
                    .find(|&(xc, xr)| (xc, xr) != (pc, pr) && map.is_free(xc, xr));
                let Some((xc, xr)) = next else { break };
                (pc, pr, nc, nr) = (nc, nr, xc, xr);
                if !is_corridor_cell(map, nc, nr) {
                    ends += 1; // ran into open space: that end is a node too
                    break;
                }
            }
        }
    }
    let mut edges = ends / 2;
    // Cycles made only of degree-2 cells have no node: count each once.
    for &(c, r) in &corridor {
        if !is_node(c, r) && !visited[idx(c, r)] {
            edges += 1;
            flood_degree2(map, c, r, &mut visited);
        }
    }
    edges
}

fn flood_degree2(map: &GridMap, c: i64, r: i64, visited: &mut [bool]) {
    let w = map.width();
    let mut stack = vec![(c, r)];
    while let Some((c, r)) = stack.pop() {
        if visited[r as usize * w + c as usize] {
            continue;
        }
        visited[r as usize * w + c as usize] = true;
        for (dc, dr) in DIRS {
            let (nc, nr) = (c + dc, r + dr);
            if is_corridor_cell(map, nc, nr) && map.free_degree(nc, nr) == 2 {
                stack.push((nc, nr));
            }
        }
    }
}

/// Open-space regions: 4-connected components of cells that have a free quadrant.
pub fn room_count(map: &GridMap) -> usize {
    room_labels(map)
        .into_iter()
        .flatten()
        .max()
        .map_or(0, |m| m + 1)
}

/// Number of corridor cells.
pub fn corridor_cell_count(map: &GridMap) -> usize {
    map.free_cells()
        .into_iter()
        .filter(|&(c, r)| is_corridor_cell(map, c as i64, r as i64))
        .count()
}

/// Number of wall cells inside the bounding box of the free cells (obstacles of an open space).
pub fn obstacle_count_in_bounds(map: &GridMap) -> usize {
    let free = map.free_cells();
    let (c0, c1) = (
        free.iter().map(|p| p.0).min().unwrap_or(0),
        free.iter().map(|p| p.0).max().unwrap_or(0),
    );
    let (r0, r1) = (
        free.iter().map(|p| p.1).min().unwrap_or(0),
        free.iter().map(|p| p.1).max().unwrap_or(0),
    );
    (r0..=r1)
        .flat_map(|r| (c0..=c1).map(move |c| (c, r)))
        .filter(|&(c, r)| !map.is_free(c as i64, r as i64))
        .count()
}

/// The base's depth: the farthest free cell from the base, in cells.
pub fn base_depth(map: &GridMap) -> u32 {
    map.bfs_distances(map.base())
        .into_iter()
        .filter(|&d| d != u32::MAX)
        .max()
        .unwrap_or(0)
}

/// Whether a chain of `robots` beacons from the base could reach every free
/// cell: every free cell is at most `robots` steps (4-neighbour moves over free
/// cells) from the base, one beacon per cell on the way, the base at step 0.
/// Necessary for complete coverage without redeploying, not sufficient.
pub fn within_reach(map: &GridMap, robots: usize) -> bool {
    base_depth(map) as usize <= robots
}

/// Independent corridor loops: the cycle rank (edges - nodes + components) of
/// the graph whose nodes are the corridor cells and the rooms (each room one
/// node), with an edge per pair of 4-adjacent corridor cells and per corridor
/// cell touching a room. Loops inside a room do not count.
pub fn loop_count(map: &GridMap) -> usize {
    let rooms = room_labels(map);
    let w = map.width();
    let (mut nodes, mut edges) = (rooms.iter().flatten().max().map_or(0, |&m| m + 1), 0);
    for (c, r) in map.free_cells() {
        if rooms[r * w + c].is_some() {
            continue;
        }
        nodes += 1;
        let (c, r) = (c as i64, r as i64);
        let mut touched: Vec<usize> = Vec::new();
        for (dc, dr) in DIRS {
            let (nc, nr) = (c + dc, r + dr);
            if !map.is_free(nc, nr) {
                continue;
            }
            match rooms[nr as usize * w + nc as usize] {
                Some(room) if !touched.contains(&room) => touched.push(room),
                Some(_) => {}
                // Each corridor-corridor pair once: from its west or north cell.
                None if dc > 0 || dr > 0 => edges += 1,
                None => {}
            }
        }
        edges += touched.len();
    }
    (edges + 1).saturating_sub(nodes) // one component: the building is connected
}

/// The room (open-space region) of each cell, numbered from 0; `None` for walls and corridors.
pub fn room_labels(map: &GridMap) -> Vec<Option<usize>> {
    let w = map.width();
    let mut label: Vec<Option<usize>> = vec![None; w * map.height()];
    let mut rooms = 0;
    for (c, r) in map.free_cells() {
        let (c, r) = (c as i64, r as i64);
        if label[r as usize * w + c as usize].is_some() || is_corridor_cell(map, c, r) {
            continue;
        }
        let mut stack = vec![(c, r)];
        while let Some((c, r)) = stack.pop() {
            let i = r as usize * w + c as usize;
            if label[i].is_some() {
                continue;
            }
            label[i] = Some(rooms);
            for (dc, dr) in DIRS {
                let (nc, nr) = (c + dc, r + dr);
                if map.is_free(nc, nr) && !is_corridor_cell(map, nc, nr) {
                    stack.push((nc, nr));
                }
            }
        }
        rooms += 1;
    }
    label
}

/// Whether the base beacon stands in open space (a room) rather than a corridor.
pub fn base_in_room(map: &GridMap) -> bool {
    let (c, r) = map.base();
    !is_corridor_cell(map, c as i64, r as i64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::format::parse_map;

    #[test]
    fn branches_of_simple_shapes() {
        let line = parse_map("#######\n#B....#\n#######\n").unwrap();
        assert_eq!(branch_count(&line), 1);
        let tee = parse_map("#######\n#B....#\n###.###\n###.###\n#######\n").unwrap();
        assert_eq!(branch_count(&tee), 3);
        let cross = parse_map("#######\n###.###\n#B....#\n###.###\n#######\n").unwrap();
        assert_eq!(branch_count(&cross), 4);
        let ring = parse_map("#####\n#B..#\n#.#.#\n#...#\n#####\n").unwrap();
        assert_eq!(branch_count(&ring), 1);
        assert_eq!(loop_count(&ring), 1);
    }

    #[test]
    fn branches_and_loops_of_cyclic_shapes() {
        // A ring with one tail: the loop from the junction back to itself, and the tail.
        let lollipop = parse_map("########\n#B..####\n#.#....#\n#...####\n########\n").unwrap();
        assert_eq!((branch_count(&lollipop), loop_count(&lollipop)), (2, 1));
        // Two junctions joined three ways (a theta): 3 branches, 2 loops.
        let theta = parse_map("#######\n#B....#\n#.#.#.#\n#.....#\n#######\n").unwrap();
        assert_eq!((branch_count(&theta), loop_count(&theta)), (3, 2));
        // A ring with tails on opposite sides: 2 ring halves + 2 tails.
        let two_tails =
            parse_map("#########\n##...####\n#B.#...##\n##...####\n#########\n").unwrap();
        assert_eq!((branch_count(&two_tails), loop_count(&two_tails)), (4, 1));
    }

    #[test]
    fn a_loop_through_a_room_counts_once() {
        // A 3 x 2 room with two doors that one corridor joins: one loop.
        let m = parse_map("########\n#B.....#\n#.####.#\n#......#\n#...####\n########\n").unwrap();
        assert_eq!(room_count(&m), 1);
        assert_eq!(loop_count(&m), 1);
        let open = parse_map("#####\n#B..#\n#...#\n#...#\n#####\n").unwrap();
        assert_eq!(loop_count(&open), 0);
    }

    #[test]
    fn reach_is_the_base_depth_against_the_swarm_size() {
        let line = parse_map("#######\n#B....#\n#######\n").unwrap();
        assert_eq!(base_depth(&line), 4);
        assert!(within_reach(&line, 4));
        assert!(!within_reach(&line, 3));
    }

    #[test]
    fn rooms_and_corridors_of_a_mixed_shape() {
        let m = parse_map("#########\n#...#####\n#...#####\n#....B..#\n#########\n").unwrap();
        assert_eq!(room_count(&m), 1);
        assert_eq!(corridor_cell_count(&m), 4);
    }
}

/// Summary statistics over generated buildings (`env stats`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    pub kind: String,
    pub level: String,
    pub generator: String,
    pub samples: usize,
    pub cells_mean: f64,
    pub branches_mean: f64,
    pub branches_std: f64,
    pub obstacles_mean: f64,
    pub rooms_mean: f64,
    pub corridor_cells_mean: f64,
    pub loops_mean: f64,
    /// Share of buildings with at least one loop.
    pub loops_share: f64,
    pub base_depth_mean: f64,
    pub base_depth_std: f64,
    pub base_depth_max: u32,
    /// Buildings by the base's depth: `base_depth_hist[d]` have depth d.
    pub base_depth_hist: Vec<usize>,
    /// The swarm size N of `reach_share`.
    pub robots: usize,
    /// Share of buildings wholly within N steps of the base (`within_reach`).
    pub reach_share: f64,
    /// Mixed buildings: the share whose base is in a room.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_in_room_share: Option<f64>,
}

fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len().max(1) as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// The paper's swarm size for a building: 20, in open spaces 15 / 18 / 20 (paper 3.5).
pub fn paper_robots(kind: super::Kind, level: super::Level) -> usize {
    match (kind, level) {
        (super::Kind::Open, super::Level::Low) => 15,
        (super::Kind::Open, super::Level::Medium) => 18,
        _ => 20,
    }
}

/// Counts of `values` by value: `hist[v]` is how many equal v.
fn histogram(values: &[u32]) -> Vec<usize> {
    let mut hist = vec![0; values.iter().max().map_or(0, |&m| m as usize + 1)];
    for &v in values {
        hist[v as usize] += 1;
    }
    hist
}

/// Measures `samples` buildings generated with seeds `seed..seed + samples`.
pub fn summarise(
    kind: super::Kind,
    level: super::Level,
    size: &super::SizeParams,
    samples: usize,
    seed: u64,
) -> Result<Summary, super::GenerateError> {
    let maps: Vec<GridMap> = (0..samples as u64)
        .map(|i| super::generate(kind, level, size, seed.wrapping_add(i)))
        .collect::<Result<_, _>>()?;
    let measure = |f: &dyn Fn(&GridMap) -> f64| -> Vec<f64> { maps.iter().map(f).collect() };
    let share = |f: &dyn Fn(&GridMap) -> bool| mean_std(&measure(&|m| f64::from(u8::from(f(m))))).0;
    let (branches_mean, branches_std) = mean_std(&measure(&|m| branch_count(m) as f64));
    let depths: Vec<u32> = maps.iter().map(base_depth).collect();
    let (base_depth_mean, base_depth_std) =
        mean_std(&depths.iter().map(|&d| f64::from(d)).collect::<Vec<_>>());
    let robots = size.robots.unwrap_or_else(|| paper_robots(kind, level));
    Ok(Summary {
        kind: format!("{kind:?}").to_lowercase(),
        level: format!("{level:?}").to_lowercase(),
        generator: format!("{:?}", size.generator).to_lowercase(),
        samples,
        cells_mean: mean_std(&measure(&|m| m.free_count() as f64)).0,
        branches_mean,
        branches_std,
        obstacles_mean: mean_std(&measure(&|m| obstacle_count_in_bounds(m) as f64)).0,
        rooms_mean: mean_std(&measure(&|m| room_count(m) as f64)).0,
        corridor_cells_mean: mean_std(&measure(&|m| corridor_cell_count(m) as f64)).0,
        loops_mean: mean_std(&measure(&|m| loop_count(m) as f64)).0,
        loops_share: share(&|m| loop_count(m) > 0),
        base_depth_mean,
        base_depth_std,
        base_depth_max: depths.iter().copied().max().unwrap_or(0),
        base_depth_hist: histogram(&depths),
        robots,
        reach_share: share(&|m| within_reach(m, robots)),
        base_in_room_share: (kind == super::Kind::Mixed).then(|| share(&base_in_room)),
    })
}
