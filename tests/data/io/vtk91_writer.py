# Writes the vtk91_*.vtu fixtures with VTK's own vtkXMLUnstructuredGridWriter (Debian
# python3-vtk9, VTK 9.1), from two_hex_ascii.vtu: run with /usr/bin/python3 in this folder.
import vtk

r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName("two_hex_ascii.vtu")
r.Update()


def write(name, mode, zlib, header64=True, encode=False):
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(name)
    w.SetInputData(r.GetOutput())
    {"appended": w.SetDataModeToAppended, "binary": w.SetDataModeToBinary}[mode]()
    (w.SetCompressorTypeToZLib if zlib else w.SetCompressorTypeToNone)()
    (w.SetHeaderTypeToUInt64 if header64 else w.SetHeaderTypeToUInt32)()
    if mode == "appended":
        (w.EncodeAppendedDataOn if encode else w.EncodeAppendedDataOff)()
    w.Write()


write("vtk91_appended_zlib.vtu", "appended", True)               # ParaView's default
write("vtk91_appended_raw32.vtu", "appended", False, header64=False)
write("vtk91_appended_b64_zlib.vtu", "appended", True, encode=True)
write("vtk91_inline_zlib.vtu", "binary", True)
write("vtk91_inline.vtu", "binary", False)
