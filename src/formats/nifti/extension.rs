//! NIfTI header extensions: the bake recipe is kept in one, after the
//! header's 4-byte extender and before the voxels. Each extension is
//! `esize` (a multiple of 16, itself included), `ecode`, then `esize − 8`
//! bytes; the recipe's is a comment (code 6) whose text starts with the
//! recipe key, so other readers (nibabel) list it as a plain comment.

use crate::volume::{recipe, Recipe};

/// The extension holding `r`: ecode 6, the key, a space, the JSON, NUL
/// padding to a multiple of 16.
pub fn recipe_extension(r: &Recipe) -> Vec<u8> {
    let text = format!("{} {}", recipe::KEY, r.to_json());
    let esize = (8 + text.len()).div_ceil(16) * 16;
    let mut out = Vec::with_capacity(esize);
    out.extend_from_slice(&(esize as i32).to_le_bytes());
    out.extend_from_slice(&recipe::NIFTI_ECODE.to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.resize(esize, 0);
    out
}

/// The recipe among the extensions of a single-file NIfTI whose header is
/// `header_len` bytes (348 or 540) and whose bytes before the voxels are
/// `head`; None when there is none. Extensions that run past `head`, or
/// claim fewer than 8 bytes, end the walk: they are the file's problem, not
/// a reason to refuse its voxels.
pub fn find_recipe(head: &[u8], header_len: usize, big_endian: bool) -> Option<Recipe> {
    if head.get(header_len).copied().unwrap_or(0) == 0 {
        return None;
    }
    let int = |at: usize| -> Option<usize> {
        let b: [u8; 4] = head.get(at..at + 4)?.try_into().ok()?;
        let x = if big_endian {
            i32::from_be_bytes(b)
        } else {
            i32::from_le_bytes(b)
        };
        usize::try_from(x).ok()
    };
    let mut pos = header_len + 4;
    while let (Some(esize), Some(ecode)) = (int(pos), int(pos + 4)) {
        if esize < 8 || pos.checked_add(esize)? > head.len() {
            return None;
        }
        let body = &head[pos + 8..pos + esize];
        if ecode == recipe::NIFTI_ECODE as usize {
            if let Some(json) = body.strip_prefix(recipe::KEY.as_bytes()) {
                return Recipe::parse_bytes(json);
            }
        }
        pos += esize;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recipe_extension_is_found_among_others() {
        let r = Recipe::new(vec![("kind".into(), "noise".into())]).unwrap();
        let mut head = vec![0u8; 348];
        head.extend_from_slice(&[1, 0, 0, 0]);
        // A foreign comment first, then the recipe.
        head.extend_from_slice(&16i32.to_le_bytes());
        head.extend_from_slice(&6i32.to_le_bytes());
        head.extend_from_slice(b"hello\0\0\0");
        let ext = recipe_extension(&r);
        assert_eq!(ext.len() % 16, 0);
        head.extend_from_slice(&ext);
        assert_eq!(find_recipe(&head, 348, false), Some(r.clone()));
        // No extender flag, or an extension running past the voxels: none.
        let mut flagless = head.clone();
        flagless[348] = 0;
        assert_eq!(find_recipe(&flagless, 348, false), None);
        assert_eq!(find_recipe(&head[..head.len() - 1], 348, false), None);
    }
}
