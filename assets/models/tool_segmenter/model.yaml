# sdslam tool segmenter
command: "scripts/train_tool_segmenter.py --cache /work/segcache"
input_width: 160
input_height: 120
input: "RGB in [0, 1], 1 x 3 x H x W"
output: "tool logits, 1 x 1 x H x W"
architecture: "U-Net, 3 levels, 8-16-32 channels"
parameters: 53361
training_frames: 720
epochs: 15
seed: 1
held_out_iou: 0.5735
held_out_iou_per_sequence:
  - {scene: heart, tool_size: 1.8, textured: true, texture: procedural, iou: 0.9543}
  - {scene: organ, tool_size: 1.2, textured: false, texture: procedural, iou: 0.9438}
  - {scene: mandala, tool_size: 0.6, textured: true, texture: procedural, iou: 0.6359}
  - {scene: heart, tool_size: 1.5, textured: true, texture: photograph, iou: 0.3471}
seconds: 1387
