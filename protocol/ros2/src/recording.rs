//! MCAP recordings with ROS 2 schemas, so a run opens in Foxglove (and `ros2 bag`-style tools)
//! and plays back: profile `ros2`, one `ros2msg` schema per type (the definition text of
//! [`RosType::msgdef`](crate::msg::RosType::msgdef)), one channel per topic, `cdr` messages —
//! the same bytes rmw_zenoh carries, so raw wire payloads can be written unchanged.
//!
//! The crate is Foxglove's `mcap` (the reference Rust implementation of the format, by its
//! authors), with zstd chunk compression only: occupancy grids shrink many times over, and
//! lz4 would add a second C library for nothing.

use crate::cdr;
use crate::error::{Error, Result};
use crate::msg::{RosMessage, RosType};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

fn merr(e: mcap::McapError) -> Error {
    Error::Mcap(e.to_string())
}

/// Writes ROS 2 messages into an MCAP file.
pub struct McapRecorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, (u16, &'static str)>,
    sequence: u32,
    messages: u64,
}

impl<W: Write + Seek> std::fmt::Debug for McapRecorder<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapRecorder")
            .field("channels", &self.channels.len())
            .field("messages", &self.messages)
            .finish()
    }
}

impl McapRecorder<BufWriter<File>> {
    /// Creates (or truncates) the file at `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let file =
            File::create(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        Self::new(BufWriter::new(file))
    }
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts a recording on `w`.
    pub fn new(w: W) -> Result<Self> {
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("fare-ros2 ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd));
        Ok(Self {
            writer: options.create(w).map_err(merr)?,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequence: 0,
            messages: 0,
        })
    }

    fn channel(&mut self, topic: &str, ty: &'static RosType) -> Result<u16> {
        if let Some(&(id, had)) = self.channels.get(topic) {
            if had != ty.name {
                return Err(Error::TopicType { topic: topic.into(), had, got: ty.name });
            }
            return Ok(id);
        }
        let schema = match self.schemas.get(ty.name) {
            Some(&id) => id,
            None => {
                let id = self
                    .writer
                    .add_schema(ty.name, "ros2msg", ty.msgdef().as_bytes())
                    .map_err(merr)?;
                self.schemas.insert(ty.name, id);
                id
            }
        };
        let id = self.writer.add_channel(schema, topic, "cdr", &BTreeMap::new()).map_err(merr)?;
        self.channels.insert(topic.to_string(), (id, ty.name));
        Ok(id)
    }

    /// Records `msg` on `topic` at `log_time_ns` (ns since the epoch, or since the start of a
    /// simulated run).
    pub fn write<M: RosMessage>(&mut self, topic: &str, log_time_ns: u64, msg: &M) -> Result<()> {
        let payload = cdr::encode(msg)?;
        self.write_cdr(topic, M::TYPE, log_time_ns, &payload)
    }

    /// Records an already encoded CDR payload (header included) of type `ty`, e.g. a sample as
    /// it came off the wire.
    pub fn write_cdr(
        &mut self,
        topic: &str,
        ty: &'static RosType,
        log_time_ns: u64,
        payload: &[u8],
    ) -> Result<()> {
        let channel_id = self.channel(topic, ty)?;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer.write_to_known_channel(&header, payload).map_err(merr)?;
        self.sequence = self.sequence.wrapping_add(1);
        self.messages += 1;
        Ok(())
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Writes the summary and footer and flushes; without it the file has no index (most
    /// readers still read it, but slowly).
    pub fn finish(mut self) -> Result<()> {
        self.writer.finish().map_err(merr)?;
        self.writer.into_inner().flush().map_err(|e| Error::Mcap(format!("flushing: {e}")))
    }
}
