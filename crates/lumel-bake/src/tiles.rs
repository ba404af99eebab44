//! Independent units of bake work: a page and a rectangle of its texels.
//! Tiles are what a later stage shards across processes and machines.

use lumel_atlas::Page;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Tile {
    pub page: u32,
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// Splits pages into tiles of at most `size × size` texels, in page then row-major order.
pub fn tiles(pages: &[Page], size: u32) -> Vec<Tile> {
    let size = size.max(1);
    let mut out = Vec::new();
    for (i, page) in pages.iter().enumerate() {
        for y in (0..page.height).step_by(size as usize) {
            for x in (0..page.width).step_by(size as usize) {
                out.push(Tile {
                    page: i as u32,
                    x,
                    y,
                    width: size.min(page.width - x),
                    height: size.min(page.height - y),
                });
            }
        }
    }
    out
}
