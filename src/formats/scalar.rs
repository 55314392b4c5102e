//! Numeric arrays as a file stores them, before they become samples: the
//! element types HDF5 datasets, VTK arrays and Zarr arrays hold, kept at their own
//! width so that a reader can check sizes and a loader choose what to hold
//! them as (8- and 16-bit integers and f32 as they are, the rest as f32).

/// Values of one element type, in the file's order, native-endian.
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar {
    U8(Vec<u8>),
    I8(Vec<i8>),
    U16(Vec<u16>),
    I16(Vec<i16>),
    U32(Vec<u32>),
    I32(Vec<i32>),
    U64(Vec<u64>),
    I64(Vec<i64>),
    F16(Vec<half::f16>),
    F32(Vec<f32>),
    F64(Vec<f64>),
}

impl Scalar {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Scalar::U8(v) => v.len(),
            Scalar::I8(v) => v.len(),
            Scalar::U16(v) => v.len(),
            Scalar::I16(v) => v.len(),
            Scalar::U32(v) => v.len(),
            Scalar::I32(v) => v.len(),
            Scalar::U64(v) => v.len(),
            Scalar::I64(v) => v.len(),
            Scalar::F16(v) => v.len(),
            Scalar::F32(v) => v.len(),
            Scalar::F64(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` widened to f64; 64-bit integers above 2^53 round.
    pub fn get_f64(&self, i: usize) -> Option<f64> {
        Some(match self {
            Scalar::U8(v) => f64::from(*v.get(i)?),
            Scalar::I8(v) => f64::from(*v.get(i)?),
            Scalar::U16(v) => f64::from(*v.get(i)?),
            Scalar::I16(v) => f64::from(*v.get(i)?),
            Scalar::U32(v) => f64::from(*v.get(i)?),
            Scalar::I32(v) => f64::from(*v.get(i)?),
            Scalar::U64(v) => *v.get(i)? as f64,
            Scalar::I64(v) => *v.get(i)? as f64,
            Scalar::F16(v) => f64::from(*v.get(i)?),
            Scalar::F32(v) => f64::from(*v.get(i)?),
            Scalar::F64(v) => *v.get(i)?,
        })
    }
}

/// Which of an array's values a volume takes, in what order: one frame, one
/// component, the axes brought to x fastest. Written once per reader and
/// applied to whichever element type the file holds.
pub trait Pick {
    /// The values of `v` the volume holds, in volscope's order.
    fn pick<T: Copy>(&self, v: &[T]) -> Vec<T>;
}

/// Every value, in the file's order.
pub struct All;

impl Pick for All {
    fn pick<T: Copy>(&self, v: &[T]) -> Vec<T> {
        v.to_vec()
    }
}

impl Scalar {
    /// The picked values as samples: 8- and 16-bit integers and f32 as they
    /// are, wider types as f32, with what that widening loses, if anything.
    pub fn to_samples(&self, p: &impl Pick) -> (crate::volume::Samples, Option<String>) {
        use super::nrrd::elements::Elem;
        use crate::volume::Samples;
        fn f32s<T: Copy>(v: Vec<T>, f: impl Fn(T) -> f32) -> Samples {
            Samples::F32(v.into_iter().map(f).collect())
        }
        match self {
            Scalar::U8(v) => (Samples::U8(p.pick(v).into()), None),
            Scalar::I8(v) => (Samples::I8(p.pick(v).into()), None),
            Scalar::U16(v) => (Samples::U16(p.pick(v).into()), None),
            Scalar::I16(v) => (Samples::I16(p.pick(v).into()), None),
            Scalar::F16(v) => (Samples::F16(p.pick(v).into()), None),
            Scalar::F32(v) => (Samples::F32(p.pick(v).into()), None),
            Scalar::U32(v) => (f32s(p.pick(v), |x| x as f32), Elem::U32.widening_warning()),
            Scalar::I32(v) => (f32s(p.pick(v), |x| x as f32), Elem::I32.widening_warning()),
            Scalar::U64(v) => (f32s(p.pick(v), |x| x as f32), Elem::U64.widening_warning()),
            Scalar::I64(v) => (f32s(p.pick(v), |x| x as f32), Elem::I64.widening_warning()),
            Scalar::F64(v) => (f32s(p.pick(v), |x| x as f32), Elem::F64.widening_warning()),
        }
    }
}
