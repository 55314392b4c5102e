//! numcodecs' `lz4` compressor (Zarr v2 `"id": "lz4"`, v3
//! `numcodecs.lz4`), which zarrs does not ship: a little-endian i32 of the
//! decoded size, then one LZ4 block. zarr-python writes it by default for
//! many v2 stores, so without it those stores would not open.
//!
//! Decoding goes through lz4_flex (pure Rust). The stored size may not
//! exceed the size the chunk's shape says, so a hostile header cannot make
//! the decoder allocate more than the chunk.

use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::sync::Arc;
use zarrs::array::codec::api::{
    BytesToBytesCodecTraits, Codec, CodecError, CodecMetadataOptions, CodecOptions, CodecPluginV2,
    CodecPluginV3, CodecTraits, CodecTraitsV2, CodecTraitsV3, PartialDecoderCapability,
    PartialEncoderCapability, RecommendedConcurrency,
};
use zarrs::array::{ArrayBytesRaw, BytesRepresentation};
use zarrs::metadata::v2::MetadataV2;
use zarrs::metadata::v3::MetadataV3;
use zarrs::metadata::Configuration;
use zarrs::plugin::{PluginCreateError, ZarrVersion};

/// The `lz4` codec (decode and encode; encode for round-trip tests).
#[derive(Clone, Debug)]
pub struct Lz4Codec {
    acceleration: i64,
}

/// Its configuration, as numcodecs writes it.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct Lz4Config {
    #[serde(default = "one")]
    acceleration: i64,
}

fn one() -> i64 {
    1
}

zarrs::plugin::impl_extension_aliases!(Lz4Codec, v3: "numcodecs.lz4", [], v2: "lz4");

inventory::submit! { CodecPluginV3::new::<Lz4Codec>() }
inventory::submit! { CodecPluginV2::new::<Lz4Codec>() }

fn from_config(c: Configuration) -> Result<Codec, PluginCreateError> {
    let v = serde_json::Value::Object(c.into());
    let cfg: Lz4Config =
        serde_json::from_value(v).map_err(|e| PluginCreateError::Other(format!("lz4: {e}")))?;
    Ok(Codec::BytesToBytes(Arc::new(Lz4Codec {
        acceleration: cfg.acceleration,
    })))
}

impl CodecTraitsV3 for Lz4Codec {
    fn create(metadata: &MetadataV3) -> Result<Codec, PluginCreateError> {
        from_config(metadata.configuration().cloned().unwrap_or_default())
    }
}

impl CodecTraitsV2 for Lz4Codec {
    fn create(metadata: &MetadataV2) -> Result<Codec, PluginCreateError> {
        from_config(metadata.configuration().clone())
    }
}

impl CodecTraits for Lz4Codec {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn configuration(
        &self,
        _version: ZarrVersion,
        _options: &CodecMetadataOptions,
    ) -> Option<Configuration> {
        let v = serde_json::json!({ "acceleration": self.acceleration });
        serde_json::from_value(v).ok()
    }

    fn partial_decoder_capability(&self) -> PartialDecoderCapability {
        PartialDecoderCapability {
            partial_read: false,
            partial_decode: false,
        }
    }

    fn partial_encoder_capability(&self) -> PartialEncoderCapability {
        PartialEncoderCapability {
            partial_encode: false,
        }
    }
}

impl BytesToBytesCodecTraits for Lz4Codec {
    fn into_dyn(self: Arc<Self>) -> Arc<dyn BytesToBytesCodecTraits> {
        self as Arc<dyn BytesToBytesCodecTraits>
    }

    fn recommended_concurrency(
        &self,
        _decoded_representation: &BytesRepresentation,
    ) -> Result<RecommendedConcurrency, CodecError> {
        Ok(RecommendedConcurrency::new_maximum(1))
    }

    fn encode<'a>(
        &self,
        decoded_value: ArrayBytesRaw<'a>,
        _options: &CodecOptions,
    ) -> Result<ArrayBytesRaw<'a>, CodecError> {
        let n = i32::try_from(decoded_value.len())
            .map_err(|_| CodecError::Other("lz4: a chunk over 2 GiB".into()))?;
        let mut out = n.to_le_bytes().to_vec();
        out.extend(lz4_flex::block::compress(&decoded_value));
        Ok(Cow::Owned(out))
    }

    fn decode<'a>(
        &self,
        encoded_value: ArrayBytesRaw<'a>,
        decoded_representation: &BytesRepresentation,
        _options: &CodecOptions,
    ) -> Result<ArrayBytesRaw<'a>, CodecError> {
        let Some((head, body)) = encoded_value.split_first_chunk::<4>() else {
            return Err(CodecError::Other(
                "lz4: a chunk shorter than its 4-byte size".into(),
            ));
        };
        let stored = i32::from_le_bytes(*head);
        let size = usize::try_from(stored)
            .map_err(|_| CodecError::Other(format!("lz4: a negative size {stored}")))?;
        if let Some(want) = decoded_representation.size() {
            if size as u64 > want {
                return Err(CodecError::Other(format!(
                    "lz4: the chunk says it holds {size} bytes, its shape {want}"
                )));
            }
        }
        let out = lz4_flex::block::decompress(body, size)
            .map_err(|e| CodecError::Other(format!("lz4: {e}")))?;
        Ok(Cow::Owned(out))
    }

    fn encoded_representation(
        &self,
        decoded_representation: &BytesRepresentation,
    ) -> BytesRepresentation {
        decoded_representation
            .size()
            .map_or(BytesRepresentation::UnboundedSize, |n| {
                BytesRepresentation::BoundedSize(
                    4 + lz4_flex::block::get_maximum_output_size(n as usize) as u64,
                )
            })
    }
}
