//! The caller's memory: input slices, output buffers with their capacities, and versioned
//! structs (`struct_size`), read and written without trusting a length or a pointer.

use gcfseg_core::error::{Error, ErrorKind, Result};

pub(crate) fn null(name: &str) -> Error {
    Error::new(ErrorKind::NullPointer, format!("{name} is NULL"))
}

/// The caller's output location `name`, or NULL_POINTER. Bind it before computing the value
/// (`*out_ref(..)? = value?` evaluates the value first), so that a NULL output is reported
/// before a missing result.
pub(crate) unsafe fn out_ref<'a, T>(p: *mut T, name: &str) -> Result<&'a mut T> {
    unsafe { p.as_mut() }.ok_or_else(|| null(name))
}

/// The body of every `*_params_default`: writes this version's whole struct.
pub(crate) unsafe fn write_defaults<T>(p: *mut T, defaults: T) -> Result<()> {
    if p.is_null() {
        return Err(null("params"));
    }
    unsafe { p.write(defaults) };
    Ok(())
}

/// A slice from the caller: NULL is allowed only for a zero length.
pub(crate) unsafe fn input_slice<'a, T>(p: *const T, len: usize, name: &str) -> Result<&'a [T]> {
    if len == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Error::new(
            ErrorKind::NullPointer,
            format!("{name} is NULL but its length is {len}"),
        ));
    }
    if len
        .checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(Error::invalid_argument(format!(
            "{name}: length {len} overflows the address space"
        )));
    }
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

pub(crate) fn check_capacity(needed: usize, len: usize, what: &str) -> Result<()> {
    if len < needed {
        Err(Error::new(
            ErrorKind::BufferTooSmall,
            format!("{what} needs {needed} entries but the buffer holds {len}"),
        ))
    } else {
        Ok(())
    }
}

pub(crate) unsafe fn output_slice<'a, T>(
    p: *mut T,
    len: usize,
    needed: usize,
    name: &str,
) -> Result<&'a mut [T]> {
    if p.is_null() {
        return Err(null(name));
    }
    check_capacity(needed, len, name)?;
    Ok(unsafe { std::slice::from_raw_parts_mut(p, needed) })
}

/// Reads a versioned struct: `struct_size` bytes of the caller's struct over the defaults, so
/// that a caller built against an older header (a shorter struct) still works. A larger struct
/// (a newer header) is refused for parameters — their unknown fields would be ignored silently
/// — and accepted for output structs, of which only the known part is written.
pub(crate) unsafe fn read_versioned<T: Copy>(
    p: *const T,
    defaults: T,
    name: &str,
    allow_larger: bool,
) -> Result<T> {
    let size = unsafe { *(p as *const usize) };
    let full = std::mem::size_of::<T>();
    let larger = size > full && !allow_larger;
    if size < std::mem::size_of::<usize>() || larger {
        return Err(Error::invalid_argument(format!(
            "{name}.struct_size is {size}; this version of gcfseg expects at most {full}: fill the struct with its _default function"
        )));
    }
    let mut out = defaults;
    unsafe {
        std::ptr::copy_nonoverlapping(
            p as *const u8,
            &mut out as *mut T as *mut u8,
            size.min(full),
        )
    };
    Ok(out)
}

/// Writes the first `min(struct_size, sizeof)` bytes of `value` into the caller's struct and
/// sets its `struct_size` to the number of bytes written.
pub(crate) unsafe fn write_versioned<T: Copy>(p: *mut T, value: T, name: &str) -> Result<()> {
    let size = unsafe { *(p as *const usize) };
    let full = std::mem::size_of::<T>();
    if size < std::mem::size_of::<usize>() {
        return Err(Error::invalid_argument(format!(
            "{name}.struct_size is {size}: set it to sizeof({name})"
        )));
    }
    let n = size.min(full);
    unsafe {
        std::ptr::copy_nonoverlapping(&value as *const T as *const u8, p as *mut u8, n);
        *(p as *mut usize) = n;
    }
    Ok(())
}

/// The body of every `*_params_default_sized`: writes the first `size` bytes (the caller's
/// sizeof) of `defaults` and sets `struct_size` to the number of bytes written.
pub(crate) unsafe fn write_defaults_sized<T: Copy>(
    p: *mut T,
    size: usize,
    defaults: T,
    name: &str,
) -> Result<()> {
    if p.is_null() {
        return Err(null("params"));
    }
    if size < std::mem::size_of::<usize>() {
        return Err(Error::invalid_argument(format!(
            "size = {size}: pass sizeof({name})"
        )));
    }
    unsafe {
        *(p as *mut usize) = size;
        write_versioned(p, defaults, name)
    }
}

/// Entry `component` of a segmentation's per-component results, or INVALID_ARGUMENT naming
/// how many there are (`what`: "segmentation", "GCF segmentation").
pub(crate) fn component_of<'a, T>(
    components: &'a [T],
    component: usize,
    what: &str,
) -> Result<&'a T> {
    components.get(component).ok_or_else(|| {
        Error::invalid_argument(format!(
            "component {component} does not exist: the last {what} has {} components",
            components.len()
        ))
    })
}

/// Writes `values` into a caller's optional array of `n` elements (nothing when it is NULL).
/// Safety: a non-NULL `out` must hold `n` elements (the caller checked the capacity).
pub(crate) unsafe fn write_optional<T>(out: *mut T, n: usize, values: impl IntoIterator<Item = T>) {
    if !out.is_null() {
        let out = unsafe { std::slice::from_raw_parts_mut(out, n) };
        for (o, v) in out.iter_mut().zip(values) {
            *o = v;
        }
    }
}
