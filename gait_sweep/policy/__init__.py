"""An exported policy: ONNX with its JSON sidecar (export), the standalone runner that drives one in plain
MuJoCo with onnxruntime (replay) and its video (animate).
"""
