//! The map text format: one character per 3 m cell, `#` wall, `.` floor,
//! `B` the base beacon's cell; lines may differ in length (the rest is wall);
//! `;` starts a comment that runs to the end of the line.

use super::grid::{Cell, GridMap};
use std::fmt;

/// A problem in a map text, with the 1-based line and column where it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapError {
    pub line: usize,
    pub col: usize,
    pub message: String,
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.col, self.message)
    }
}

impl std::error::Error for MapError {}

fn err(line: usize, col: usize, message: impl Into<String>) -> MapError {
    MapError {
        line,
        col,
        message: message.into(),
    }
}

/// Map rows as read: (line number, cells, column of each cell).
struct RawRow {
    line: usize,
    cells: Vec<Cell>,
}

/// Parses map text into a grid map, naming the line and column of any problem.
pub fn parse_map(text: &str) -> Result<GridMap, MapError> {
    let mut rows: Vec<RawRow> = Vec::new();
    let mut base: Option<(usize, usize, usize, usize)> = None; // (c, r, line, col)
    for (i, raw_line) in text.lines().enumerate() {
        let line_no = i + 1;
        let content = raw_line.split(';').next().unwrap_or("").trim_end();
        if content.is_empty() {
            if rows.is_empty() {
                continue; // leading blank or comment lines
            }
            rows.push(RawRow {
                line: line_no,
                cells: Vec::new(),
            });
            continue;
        }
        let r = rows.len();
        let mut cells = Vec::with_capacity(content.len());
        for (j, ch) in content.chars().enumerate() {
            let col_no = j + 1;
            let cell = match ch {
                '#' | ' ' => Cell::Wall,
                '.' => Cell::Free,
                'B' => {
                    if let Some((_, _, l, c)) = base {
                        return Err(err(
                            line_no,
                            col_no,
                            format!(
                                "a second base cell 'B' (the first is at line {l}, column {c})"
                            ),
                        ));
                    }
                    base = Some((j, r, line_no, col_no));
                    Cell::Free
                }
                '\t' => return Err(err(line_no, col_no, "tab character; use '#' for walls")),
                other => {
                    return Err(err(
                        line_no,
                        col_no,
                        format!("unknown character {other:?}; expected '#', '.' or 'B'"),
                    ))
                }
            };
            cells.push(cell);
        }
        rows.push(RawRow {
            line: line_no,
            cells,
        });
    }
    while rows.last().is_some_and(|r| r.cells.is_empty()) {
        rows.pop();
    }
    if rows.is_empty() {
        return Err(err(1, 1, "the map is empty"));
    }
    let Some((bc, br, _, _)) = base else {
        let last = rows.last().map_or(1, |r| r.line);
        return Err(err(last, 1, "no base cell 'B' in the map"));
    };
    let width = rows.iter().map(|r| r.cells.len()).max().unwrap_or(0);
    let height = rows.len();
    let mut cells = vec![Cell::Wall; width * height];
    for (r, row) in rows.iter().enumerate() {
        cells[r * width..r * width + row.cells.len()].copy_from_slice(&row.cells);
    }
    let map = GridMap::from_cells(width, height, cells, (bc, br));
    if let Some(&(c, r)) = map.unreachable_cells().first() {
        return Err(err(
            rows[r].line,
            c + 1,
            "free cell not reachable from the base cell 'B'",
        ));
    }
    Ok(map)
}

/// Prints a map in the text format; `parse_map(&print_map(m)) == m`.
pub fn print_map(map: &GridMap) -> String {
    let mut out = String::with_capacity((map.width() + 1) * map.height());
    for r in 0..map.height() {
        for c in 0..map.width() {
            let ch = if (c, r) == map.base() {
                'B'
            } else if map.is_free(c as i64, r as i64) {
                '.'
            } else {
                '#'
            };
            out.push(ch);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let text = "#####\n#B..#\n#.#.#\n#...#\n#####\n";
        let map = parse_map(text).unwrap();
        assert_eq!(print_map(&map), text);
        assert_eq!(parse_map(&print_map(&map)).unwrap(), map);
    }

    #[test]
    fn ragged_lines_and_comments() {
        let map = parse_map("; a comment\n###\n#B..  ; trailing\n###\n").unwrap();
        assert_eq!(map.width(), 4);
        assert_eq!(map.free_count(), 3);
    }

    #[test]
    fn errors_name_line_and_column() {
        assert_eq!(
            parse_map("###\n#Bx\n").unwrap_err(),
            err(2, 3, "unknown character 'x'; expected '#', '.' or 'B'")
        );
        let e = parse_map("#B#\n#B#\n").unwrap_err();
        assert_eq!((e.line, e.col), (2, 2));
        assert!(parse_map("###\n#.#\n")
            .unwrap_err()
            .message
            .contains("no base"));
        assert!(parse_map("; only a comment\n")
            .unwrap_err()
            .message
            .contains("empty"));
        let e = parse_map("#####\n#B#.#\n#####\n").unwrap_err();
        assert_eq!((e.line, e.col), (2, 4));
    }
}
