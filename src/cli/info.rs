//! `cablespace info`: the GPU adapters and the CPU backend.

use std::fmt::Write as _;

use anyhow::Result;
use clap::Args;

use cablespace::backend::{cpu, gpu};
use cablespace::error::Bytes;

use super::common::emit;

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &InfoArgs) -> Result<()> {
    let adapters = gpu::list_adapters();
    if args.json {
        let report = serde_json::json!({
            "cablespace_version": env!("CARGO_PKG_VERSION"),
            "cpu_backend": cpu::describe(),
            "gpu_adapters": adapters,
        });
        return emit(&(serde_json::to_string_pretty(&report)? + "\n"));
    }
    let mut t = String::new();
    writeln!(t, "cablespace {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(t, "CPU backend: {}", cpu::describe())?;
    if adapters.is_empty() {
        writeln!(t, "GPU adapters: none found; {}", gpu::INSTALL_HINT)?;
    } else {
        writeln!(t, "GPU adapters (best first; --backend auto uses the first unless it is a software one, then the CPU backend; --adapter NAME picks another):")?;
    }
    for (i, a) in adapters.iter().enumerate() {
        writeln!(t, "  {}. {}", i + 1, a.describe())?;
        writeln!(
            t,
            "     max storage binding {}, max buffer {}, {} workgroups per dimension, {} invocations per workgroup, f64 in shaders: {}, timestamp queries: {}",
            Bytes(a.max_storage_buffer_binding_size),
            Bytes(a.max_buffer_size),
            a.max_compute_workgroups_per_dimension,
            a.max_compute_invocations_per_workgroup,
            if a.shader_f64 { "yes" } else { "no" },
            if a.timestamp_query { "yes" } else { "no" },
        )?;
    }
    writeln!(t, "WGPU_BACKEND (e.g. vulkan, gl) restricts the backends searched.")?;
    emit(&t)
}
