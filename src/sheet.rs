//! Contact sheets: pictures laid out in a labelled grid, one row per
//! [`Row`] (say, one subject), its tiles left to right (say, its views).
//!
//! Each column is as wide as its widest tile and each row as tall as its
//! tallest; a tile sits centred in its column and at the bottom of its row,
//! so its label (in a band under the row) stays right under it. A row's
//! own label, if any, is in a band above it. Tiles are copied verbatim:
//! the [`Rect`]s of the returned [`Sheet`] crop them back byte for byte.

use crate::error::{Error, Result};
use crate::image::Rgba;
use crate::text;

/// The margin around the grid and the gap between its tiles and rows, in pixels.
const GAP: u32 = 8;

/// The space above and below a label inside its band, in pixels.
const PAD: u32 = 3;

/// The largest label pixel height, used for tiles at least `FULL_LABEL_TILE` pixels across.
const LABEL_PX: f32 = 16.0;

/// The smallest label pixel height, however small the tiles.
const MIN_LABEL_PX: f32 = 9.0;

/// The tile size (its smaller side, in pixels) from which labels have their full height.
const FULL_LABEL_TILE: f32 = 120.0;

/// The largest width or height of a sheet, in pixels.
const MAX_SIDE: u64 = 1 << 15;

/// One row of a contact sheet.
#[derive(Clone, Debug)]
pub struct Row {
    /// Written in a band above the row (say, a subject's file name); none if `None` or empty.
    pub label: Option<String>,
    /// The row's pictures, left to right, each with the label written under it (say, "left").
    pub tiles: Vec<(String, Rgba)>,
}

/// Where a tile lies on a sheet, in pixels from its top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// The tile's left column.
    pub x: u32,
    /// The tile's top row.
    pub y: u32,
    /// The tile's width.
    pub width: u32,
    /// The tile's height.
    pub height: u32,
}

/// A composed contact sheet.
#[derive(Clone, Debug)]
pub struct Sheet {
    /// The whole sheet, opaque.
    pub image: Rgba,
    /// Where each tile was copied: `tiles[row][column]`, in the order of the input.
    pub tiles: Vec<Vec<Rect>>,
}

/// Where one row's parts lie vertically.
#[derive(Clone, Copy, Debug)]
struct RowPlace {
    /// The top of the band of the row's label, if it has one.
    label_band: Option<u32>,
    /// The top of the row's tiles.
    top: u32,
    /// The height of the row's tallest tile.
    height: u32,
    /// The top of the band of the tiles' labels, if any tile has one.
    tile_band: Option<u32>,
}

/// The whole grid's geometry.
#[derive(Clone, Debug)]
struct Layout {
    width: u32,
    height: u32,
    /// The labels' pixel height.
    px: f32,
    /// Each column's left edge and width.
    columns: Vec<(u32, u32)>,
    rows: Vec<RowPlace>,
}

/// A label that is there: `None` for none or an empty one.
fn present(label: &Option<String>) -> Option<&str> {
    label.as_deref().filter(|l| !l.is_empty())
}

/// Refuses input that makes no sheet: no rows, a row without tiles, or a
/// tile whose pixels do not match its size.
fn check(rows: &[Row]) -> Result<()> {
    if rows.is_empty() {
        return Err(Error::Usage("a contact sheet needs at least one row of pictures".into()));
    }
    for (r, row) in rows.iter().enumerate() {
        if row.tiles.is_empty() {
            return Err(Error::Usage(format!("row {} of the contact sheet has no pictures", r + 1)));
        }
        for (name, tile) in &row.tiles {
            if tile.pixels.len() as u64 != tile.width as u64 * tile.height as u64 * 4 {
                return Err(Error::Usage(format!(
                    "the picture {name:?} of row {} holds {} bytes, not the {} of a {}x{} RGBA picture",
                    r + 1,
                    tile.pixels.len(),
                    tile.width as u64 * tile.height as u64 * 4,
                    tile.width,
                    tile.height
                )));
            }
        }
    }
    Ok(())
}

/// The labels' pixel height: full for tiles at least `FULL_LABEL_TILE`
/// pixels across, in proportion to the smallest tile's smaller side below.
fn label_px(rows: &[Row]) -> f32 {
    let smallest = rows.iter().flat_map(|r| &r.tiles).map(|(_, t)| t.width.min(t.height)).min().unwrap_or(0);
    (LABEL_PX * smallest as f32 / FULL_LABEL_TILE).clamp(MIN_LABEL_PX, LABEL_PX)
}

impl Layout {
    /// The geometry of a sheet of `rows` (already checked).
    fn of(rows: &[Row]) -> Result<Layout> {
        let px = label_px(rows);
        let band = text::line_height(px) + 2 * PAD;
        let count = rows.iter().map(|r| r.tiles.len()).max().unwrap_or(0);
        let mut columns = Vec::with_capacity(count);
        let mut x = GAP as u64;
        for c in 0..count {
            let width = rows.iter().filter_map(|r| r.tiles.get(c)).map(|(_, t)| t.width).max().unwrap_or(0);
            columns.push((x.min(MAX_SIDE) as u32, width));
            x += width as u64 + GAP as u64;
        }
        let mut places = Vec::with_capacity(rows.len());
        let mut y = GAP as u64;
        for row in rows {
            let label_band = present(&row.label).map(|_| y);
            y += label_band.map_or(0, |_| band as u64);
            let top = y;
            let height = row.tiles.iter().map(|(_, t)| t.height).max().unwrap_or(0);
            y += height as u64;
            let tile_band = row.tiles.iter().any(|(name, _)| !name.is_empty()).then_some(y);
            y += tile_band.map_or(0, |_| band as u64) + GAP as u64;
            let clamp = |v: u64| v.min(MAX_SIDE) as u32;
            places.push(RowPlace {
                label_band: label_band.map(clamp),
                top: clamp(top),
                height,
                tile_band: tile_band.map(clamp),
            });
        }
        if x > MAX_SIDE || y > MAX_SIDE {
            return Err(Error::Usage(format!(
                "the contact sheet would be {x}x{y} pixels, more than {MAX_SIDE} on a side: give fewer or smaller pictures"
            )));
        }
        Ok(Layout { width: x as u32, height: y as u32, px, columns, rows: places })
    }

    /// Where a `width` x `height` tile in column `column` of row `row` lies.
    fn rect(&self, row: usize, column: usize, width: u32, height: u32) -> Rect {
        let (left, column_width) = self.columns[column];
        let place = self.rows[row];
        Rect { x: left + (column_width - width) / 2, y: place.top + (place.height - height), width, height }
    }
}

/// Black on a light background, white on a dark one (by its luminance).
fn label_colour(background: [u8; 3]) -> [u8; 3] {
    let [r, g, b] = background.map(f32::from);
    if 0.2126 * r + 0.7152 * g + 0.0722 * b >= 128.0 {
        [0, 0, 0]
    } else {
        [255, 255, 255]
    }
}

/// Copies `tile` into `image` at `rect` (of the tile's size, inside the image), row by row.
fn copy(image: &mut Rgba, tile: &Rgba, rect: Rect) {
    let row_bytes = rect.width as usize * 4;
    for y in 0..rect.height as usize {
        let from = y * row_bytes;
        let to = ((rect.y as usize + y) * image.width as usize + rect.x as usize) * 4;
        image.pixels[to..to + row_bytes].copy_from_slice(&tile.pixels[from..from + row_bytes]);
    }
}

/// Lays `rows` out as a contact sheet on `background`, each tile copied
/// verbatim with its label centred under it (shortened with a leading "…"
/// to the tile's width) and each row's label above it. Refuses (with
/// `Error::Usage`) no rows, a row without tiles, a tile whose pixels do not
/// match its size, and a sheet over 32768 pixels on a side.
pub fn compose(rows: &[Row], background: [u8; 3]) -> Result<Sheet> {
    check(rows)?;
    let layout = Layout::of(rows)?;
    let [r, g, b] = background;
    let mut image = Rgba::filled(layout.width, layout.height, [r, g, b, 255]);
    let colour = label_colour(background);
    let mut tiles = Vec::with_capacity(rows.len());
    for (r, row) in rows.iter().enumerate() {
        let place = layout.rows[r];
        if let (Some(label), Some(band)) = (present(&row.label), place.label_band) {
            let label = text::fit(label, layout.px, layout.width.saturating_sub(2 * GAP));
            text::draw(&mut image, GAP as i32, (band + PAD) as i32, layout.px, colour, &label);
        }
        let mut rects = Vec::with_capacity(row.tiles.len());
        for (c, (name, tile)) in row.tiles.iter().enumerate() {
            let rect = layout.rect(r, c, tile.width, tile.height);
            copy(&mut image, tile, rect);
            if let Some(band) = place.tile_band {
                let label = text::fit(name, layout.px, rect.width);
                let x = rect.x + (rect.width - text::width(&label, layout.px)) / 2;
                text::draw(&mut image, x as i32, (band + PAD) as i32, layout.px, colour, &label);
            }
            rects.push(rect);
        }
        tiles.push(rects);
    }
    Ok(Sheet { image, tiles })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A picture whose every pixel differs from its neighbours and from other seeds'.
    fn pattern(width: u32, height: u32, seed: u32) -> Rgba {
        let mut pixels = Vec::with_capacity(width as usize * height as usize * 4);
        for y in 0..height {
            for x in 0..width {
                let v = (x.wrapping_mul(2654435761) ^ y.wrapping_mul(40503) ^ seed.wrapping_mul(97)).to_le_bytes();
                pixels.extend_from_slice(&[v[0], v[1], v[2], 255]);
            }
        }
        Rgba { width, height, pixels }
    }

    /// The part of `image` under `rect`.
    fn crop(image: &Rgba, rect: Rect) -> Rgba {
        let mut pixels = Vec::new();
        for y in rect.y..rect.y + rect.height {
            for x in rect.x..rect.x + rect.width {
                pixels.extend_from_slice(&image.at(x, y));
            }
        }
        Rgba { width: rect.width, height: rect.height, pixels }
    }

    /// Two rows of tiles of different sizes, with labels long and short.
    fn mixed() -> Vec<Row> {
        vec![
            Row {
                label: Some("subject-0001_whole_brain_tractography.vtk".into()),
                tiles: vec![
                    ("left".into(), pattern(150, 100, 1)),
                    ("a label far too long for its tile".into(), pattern(60, 130, 2)),
                ],
            },
            Row {
                label: None,
                tiles: vec![
                    ("top".into(), pattern(90, 70, 3)),
                    ("front".into(), pattern(110, 90, 4)),
                    ("right".into(), pattern(40, 40, 5)),
                ],
            },
        ]
    }

    #[test]
    fn tiles_crop_back_to_their_pixels() {
        let rows = mixed();
        for background in [[255, 255, 255], [0, 0, 0], [128, 40, 200]] {
            let sheet = compose(&rows, background).expect("a sheet");
            assert_eq!(sheet.tiles.len(), rows.len());
            for (row, rects) in rows.iter().zip(&sheet.tiles) {
                assert_eq!(rects.len(), row.tiles.len());
                for ((name, tile), &rect) in row.tiles.iter().zip(rects) {
                    assert_eq!(&crop(&sheet.image, rect), tile, "tile {name:?}");
                }
            }
        }
    }

    #[test]
    fn labels_draw_in_their_bands_only() {
        let rows = mixed();
        let background = [250, 250, 240];
        let sheet = compose(&rows, background).expect("a sheet");
        let layout = Layout::of(&rows).expect("a layout");
        let in_tile = |x: u32, y: u32| {
            sheet.tiles.iter().flatten().any(|r| x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height)
        };
        let bands: Vec<u32> = layout.rows.iter().flat_map(|p| [p.label_band, p.tile_band]).flatten().collect();
        assert_eq!(bands.len(), 3);
        let band = text::line_height(layout.px) + 2 * PAD;
        let in_band = |y: u32| bands.iter().position(|&b| y >= b && y < b + band);
        let mut drawn = vec![0; bands.len()];
        for y in 0..sheet.image.height {
            for x in 0..sheet.image.width {
                if in_tile(x, y) || sheet.image.at(x, y) == [250, 250, 240, 255] {
                    continue;
                }
                let band = in_band(y).unwrap_or_else(|| panic!("a label pixel at ({x}, {y}) is outside every band"));
                drawn[band] += 1;
            }
        }
        assert!(drawn.iter().all(|&n| n > 0), "pixels drawn per band: {drawn:?}");
    }

    #[test]
    fn label_colour_follows_the_background() {
        assert_eq!(label_colour([255, 255, 255]), [0, 0, 0]);
        assert_eq!(label_colour([200, 230, 200]), [0, 0, 0]);
        assert_eq!(label_colour([0, 0, 0]), [255, 255, 255]);
        assert_eq!(label_colour([20, 30, 90]), [255, 255, 255]);
    }

    #[test]
    fn two_by_three_sheet_has_the_layout_size() {
        let rows: Vec<Row> = (0..2)
            .map(|r| Row {
                label: Some(format!("subject {r}")),
                tiles: (0..3).map(|c| (format!("view {c}"), pattern(100, 80, r * 3 + c))).collect(),
            })
            .collect();
        let sheet = compose(&rows, [255, 255, 255]).expect("a sheet");
        let band = text::line_height(16.0 * 80.0 / 120.0) + 2 * PAD;
        assert_eq!(sheet.image.width, GAP + 3 * 100 + 2 * GAP + GAP);
        assert_eq!(sheet.image.height, GAP + 2 * (band + 80 + band) + GAP + GAP);
        assert_eq!(
            sheet.tiles[1][2],
            Rect { x: GAP + 2 * (100 + GAP), y: GAP + band + 80 + band + GAP + band, width: 100, height: 80 }
        );
    }

    #[test]
    fn small_tiles_get_smaller_labels() {
        let small = [Row { label: None, tiles: vec![("x".into(), pattern(30, 30, 0))] }];
        let large = [Row { label: None, tiles: vec![("x".into(), pattern(300, 200, 0))] }];
        assert_eq!(label_px(&small), MIN_LABEL_PX);
        assert_eq!(label_px(&large), LABEL_PX);
    }

    #[test]
    fn empty_or_broken_input_is_refused() {
        assert!(matches!(compose(&[], [0, 0, 0]), Err(Error::Usage(_))));
        let empty_row = Row { label: Some("nothing".into()), tiles: vec![] };
        assert!(matches!(compose(&[empty_row], [0, 0, 0]), Err(Error::Usage(_))));
        let broken = Rgba { width: 4, height: 4, pixels: vec![0; 10] };
        let row = Row { label: None, tiles: vec![("broken".into(), broken)] };
        assert!(matches!(compose(&[row], [0, 0, 0]), Err(Error::Usage(_))));
        let huge = Rgba { width: 40_000, height: 1, pixels: vec![0; 160_000] };
        let row = Row { label: None, tiles: vec![("wide".into(), huge)] };
        assert!(matches!(compose(&[row], [0, 0, 0]), Err(Error::Usage(_))));
    }
}
