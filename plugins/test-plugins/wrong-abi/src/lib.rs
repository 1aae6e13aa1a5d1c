//! Exports the clusterfold entry symbol with a table header from a future ABI version: the
//! host must refuse it after reading only the version field.

/// The first two fields every plugin table starts with.
#[repr(C)]
pub struct TableHeader {
    abi_version: u32,
    table_size: u32,
}

static HEADER: TableHeader = TableHeader {
    abi_version: 999,
    table_size: 8,
};

/// The entry point, returning a header the host cannot accept.
#[no_mangle]
pub extern "C" fn clusterfold_plugin_entry() -> *const TableHeader {
    &HEADER
}
