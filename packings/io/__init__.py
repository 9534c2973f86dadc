"""Files: the toolkit's own netCDF files, written atomically, and packings from other codes.

``files`` writes and reads every file the toolkit makes (atomic writes, one-line
messages that say what a file is); ``importing`` (:func:`import_packing`) reads a
packing made by another code, one module per format: ``text`` (CSV and whitespace),
``numpy_files`` (``.npy``, ``.npz``), ``xyz`` (extended XYZ), ``gsd_files``
(HOOMD-blue) and ``lammps`` (data and dump files); ``formats`` names them and maps
suffixes to them.
"""

from .._support.lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "FORMATS": "formats",
        "ImportResult": "importing",
        "PackingImportError": "importing",
        "atomic_path": "files",
        "import_packing": "importing",
        "write_dataset": "files",
        "write_text": "files",
    },
)
