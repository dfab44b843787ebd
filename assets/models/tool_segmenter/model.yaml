# sdslam tool segmenter
command: "scripts/train_tool_segmenter.py --sdslam /work/sdslam_seg --cache /work/segcache --out /work/seg_model2"
input_width: 128
input_height: 96
input: "RGB in [0, 1], 1 x 3 x H x W"
output: "tool logits, 1 x 1 x H x W"
architecture: "U-Net, 3 levels, 8-16-32 channels"
parameters: 53361
training_frames: 1080
tool_free_frames: 477
random_textures: 56
epochs: 25
seed: 1
held_out_iou: 0.8468
held_out_iou_per_sequence:
  - {scene: heart, tool_size: 1.8, textured: true, texture: procedural, iou: 0.9109}
  - {scene: organ, tool_size: 1.2, textured: false, texture: procedural, iou: 0.9135}
  - {scene: mandala, tool_size: 0.6, textured: true, texture: procedural, iou: 0.4795}
  - {scene: heart, tool_size: 1.5, textured: true, texture: photograph, iou: 0.8150}
seconds: 776
