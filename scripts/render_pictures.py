#!/usr/bin/env python3
"""Offscreen pictures of a `feaprep run` output folder, with VTK (python3-vtk9).

    render_pictures.py RUN_DIR PREFIX [--view x,y,z] [--up x,y,z]

writes PREFIX_radii.png (the error-zone radii the last iteration used, on the original
surface), PREFIX_simplified.png (the last simplified surface, edges shown) and
PREFIX_von_mises.png (von Mises stress on the last volume mesh, edges shown). Without a
display, run it under xvfb-run (scripts/docs_pictures.sh does).
"""
import argparse
import json
import os
import sys

import vtk


def read(path):
    reader = vtk.vtkXMLPolyDataReader() if path.endswith(".vtp") else vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    if reader.GetOutput().GetNumberOfPoints() == 0:
        sys.exit(f"render_pictures: {path}: no points (missing or unreadable)")
    return reader.GetOutput()


def render(data, array, title, out, view, up, log=False, edges=False, association="point", top=None):
    geometry = vtk.vtkDataSetSurfaceFilter()
    geometry.SetInputData(data)
    mapper = vtk.vtkDataSetMapper()
    mapper.SetInputConnection(geometry.GetOutputPort())
    lut = vtk.vtkLookupTable()
    if array:
        values = (data.GetPointData() if association == "point" else data.GetCellData()).GetArray(array)
        lo, hi = values.GetRange()
        if top:
            hi = top  # above it: the top colour
        if log:
            lut.SetScaleToLog10()
            lo = max(lo, hi * 1e-4)
        lut.SetHueRange(0.667, 0.0)  # blue (low) to red (high)
        lut.Build()
        mapper.SetLookupTable(lut)
        mapper.SetScalarRange(lo, hi)
        mapper.SetScalarModeToUsePointFieldData() if association == "point" else mapper.SetScalarModeToUseCellFieldData()
        mapper.SelectColorArray(array)
        mapper.ScalarVisibilityOn()
    else:
        mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    if not array:
        actor.GetProperty().SetColor(0.85, 0.85, 0.8)
    if edges:
        actor.GetProperty().EdgeVisibilityOn()
        actor.GetProperty().SetEdgeColor(0.15, 0.15, 0.15)
        actor.GetProperty().SetLineWidth(0.6)
    renderer = vtk.vtkRenderer()
    renderer.SetBackground(1, 1, 1)
    renderer.AddActor(actor)
    if array:
        bar = vtk.vtkScalarBarActor()
        bar.SetLookupTable(lut)
        bar.SetTitle(title)
        bar.SetNumberOfLabels(5)
        bar.SetWidth(0.09)
        bar.SetHeight(0.6)
        bar.SetPosition(0.88, 0.2)
        for p in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
            p.SetColor(0, 0, 0)
            p.ItalicOff()
            p.ShadowOff()
        bar.GetTitleTextProperty().SetFontSize(14)
        renderer.AddActor2D(bar)
    else:
        text = vtk.vtkTextActor()
        text.SetInput(title)
        text.GetTextProperty().SetColor(0, 0, 0)
        text.GetTextProperty().SetFontSize(16)
        text.SetPosition(10, 10)
        renderer.AddActor2D(text)
    camera = renderer.GetActiveCamera()
    camera.SetPosition(*view)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetViewUp(*up)
    renderer.ResetCamera()
    camera.Zoom(1.25)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(900, 600)
    window.AddRenderer(renderer)
    window.Render()
    image = vtk.vtkWindowToImageFilter()
    image.SetInput(window)
    image.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(out + ".tmp.png")
    writer.SetInputConnection(image.GetOutputPort())
    writer.Write()
    os.replace(out + ".tmp.png", out)
    print(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("prefix")
    ap.add_argument("--view", default="1,-1.2,0.9")
    ap.add_argument("--up", default="0,0,1")
    a = ap.parse_args()
    view = [float(x) for x in a.view.split(",")]
    up = [float(x) for x in a.up.split(",")]
    with open(os.path.join(a.run_dir, "report.json")) as f:
        report = json.load(f)
    last = report["iterations"][-1]["iteration"]
    it = os.path.join(a.run_dir, "iter_%03d_" % last)
    render(read(it + "zones.vtp"), "radius", "zone radius", a.prefix + "_radii.png", view, up, log=True)
    surface = read(it + "surface.vtp")
    render(surface, None, "iteration %d: simplified surface, %d faces" % (last, surface.GetNumberOfCells()),
           a.prefix + "_simplified.png", view, up, edges=True)
    # the colour range ends at the peak away from the supports: the singular stress at the
    # edges of a fixed region would otherwise leave everything else blue
    top = report["iterations"][-1].get("max_von_mises_off_supports") or None
    render(read(it + "volume.vtu"), "von_mises", "von Mises", a.prefix + "_von_mises.png", view, up, top=top)


if __name__ == "__main__":
    main()
