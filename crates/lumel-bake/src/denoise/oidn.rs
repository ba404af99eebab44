//! The Open Image Denoise backend ([`Denoiser::Oidn`](super::Denoiser::Oidn)): each page is
//! padded ([`super::pad`]), filtered whole by OIDN's `RTLightmap` filter on a CPU device,
//! and its empty texels put back as they were. `RTLightmap` reads HDR colour only (no albedo
//! or normal images), so the page's values go in as they are, in lux.

use super::error::DenoiserError;
use super::pad::pad;
use super::report::DenoiseReport;
use lumel_scene::Lightmap;
use oidn::sys::*;
use std::ffi::{c_void, CStr};
use std::ptr;
use std::time::Instant;

/// Rings of dilation before push-pull: wider than the gaps between charts, so a chart's
/// border sees its own values mirrored out, not its neighbour's.
const PAD_RINGS: u32 = 8;

/// An OIDN device, released on drop.
struct Device(OIDNDevice);

impl Device {
    /// A committed CPU device on `threads` threads (0: OIDN's default, every core), not
    /// pinning threads to cores.
    fn cpu(threads: usize) -> Result<Self, DenoiserError> {
        // SAFETY: plain C calls; the handle is checked before use and released by `Drop`.
        unsafe {
            let handle = oidnNewDevice(OIDNDeviceType_OIDN_DEVICE_TYPE_CPU);
            if handle.is_null() {
                return Err(error(ptr::null_mut()).unwrap_or_else(|| {
                    DenoiserError::Oidn("no CPU device (is libOpenImageDenoise_device_cpu installed?)".into())
                }));
            }
            let device = Device(handle);
            oidnSetDeviceInt(handle, c"numThreads".as_ptr(), threads.min(i32::MAX as usize) as i32);
            oidnSetDeviceBool(handle, c"setAffinity".as_ptr(), false);
            oidnCommitDevice(handle);
            device.check()?;
            Ok(device)
        }
    }

    /// The device's pending error, if any.
    fn check(&self) -> Result<(), DenoiserError> {
        // SAFETY: the handle is a live device.
        unsafe { error(self.0) }.map_or(Ok(()), Err)
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: the handle was made by `oidnNewDevice` and is released once.
        unsafe { oidnReleaseDevice(self.0) }
    }
}

/// An `RTLightmap` filter, released on drop (before its device: field order where held).
struct Filter(OIDNFilter);

impl Filter {
    fn lightmap(device: &Device) -> Result<Self, DenoiserError> {
        // SAFETY: the device is live; a null filter is reported, not used.
        let handle = unsafe { oidnNewFilter(device.0, c"RTLightmap".as_ptr()) };
        device.check()?;
        if handle.is_null() {
            return Err(DenoiserError::Oidn("no RTLightmap filter in this build of the library".into()));
        }
        Ok(Filter(handle))
    }

    /// Filters `color` (`width × height` RGB) into `output`.
    fn run(
        &self,
        device: &Device,
        color: &mut [[f32; 3]],
        output: &mut [[f32; 3]],
        width: usize,
        height: usize,
    ) -> Result<(), DenoiserError> {
        assert!(color.len() == width * height && output.len() == color.len());
        // SAFETY: both images are `width × height` packed float3, borrowed for the whole
        // (synchronous) execution and unset before the borrows end.
        unsafe {
            let f = self.0;
            let image = |name: &CStr, data: *mut [f32; 3]| {
                oidnSetSharedFilterImage(
                    f,
                    name.as_ptr(),
                    data as *mut c_void,
                    OIDNFormat_OIDN_FORMAT_FLOAT3,
                    width,
                    height,
                    0,
                    0,
                    0,
                )
            };
            image(c"color", color.as_mut_ptr());
            image(c"output", output.as_mut_ptr());
            oidnSetFilterBool(f, c"directional".as_ptr(), false);
            oidnCommitFilter(f);
            let committed = device.check();
            if committed.is_ok() {
                oidnExecuteFilter(f);
            }
            oidnUnsetFilterImage(f, c"color".as_ptr());
            oidnUnsetFilterImage(f, c"output".as_ptr());
            committed.and_then(|_| device.check())
        }
    }
}

impl Drop for Filter {
    fn drop(&mut self) {
        // SAFETY: the handle was made by `oidnNewFilter` and is released once.
        unsafe { oidnReleaseFilter(self.0) }
    }
}

/// The error pending on `device` (null: errors of device creation), taking it.
///
/// # Safety
/// `device` is null or a live device.
unsafe fn error(device: OIDNDevice) -> Option<DenoiserError> {
    let mut message: *const std::os::raw::c_char = ptr::null();
    // SAFETY: per this function's contract; the message is copied before the next call.
    let code = unsafe { oidnGetDeviceError(device, &mut message) };
    if code == OIDNError_OIDN_ERROR_NONE {
        return None;
    }
    let text = if message.is_null() {
        String::new()
    } else {
        // SAFETY: OIDN returns a NUL-terminated string valid until its next call.
        unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned()
    };
    Some(DenoiserError::Oidn(format!("{text} (error code {code})")))
}

/// Whether a CPU device and its `RTLightmap` filter can be made.
pub fn probe() -> Result<(), DenoiserError> {
    let device = Device::cpu(1)?;
    Filter::lightmap(&device).map(drop)
}

/// Denoises `pages` in place with OIDN's `RTLightmap` filter on `threads` threads (0: every
/// core). `owned[page][texel]` is false for the texels no triangle owns: they are padded from
/// the charts for the filter and come out as they went in. Non-finite values go in as 0.
pub fn denoise_oidn(
    pages: &mut [Lightmap],
    owned: &[Vec<bool>],
    threads: usize,
) -> Result<DenoiseReport, DenoiserError> {
    let start = Instant::now();
    assert_eq!(owned.len(), pages.len(), "one mask per page");
    let device = Device::cpu(threads)?;
    let filter = Filter::lightmap(&device)?;
    let mut texels = 0u64;
    for (lm, owned) in pages.iter_mut().zip(owned) {
        assert_eq!(owned.len(), lm.texels.len(), "one flag per texel");
        if !owned.iter().any(|o| *o) {
            continue;
        }
        let (w, h) = (lm.width as usize, lm.height as usize);
        let mut color: Vec<[f32; 3]> =
            lm.texels.iter().map(|t| t.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 })).collect();
        pad(&mut color, owned, w, h, PAD_RINGS);
        let mut output = vec![[0.0; 3]; w * h];
        filter.run(&device, &mut color, &mut output, w, h)?;
        for ((t, o), owned) in lm.texels.iter_mut().zip(&output).zip(owned) {
            if *owned {
                *t = *o;
                texels += 1;
            }
        }
    }
    drop(filter);
    Ok(DenoiseReport { texels, passes: 1, seconds: start.elapsed().as_secs_f64(), ..Default::default() })
}
