include: base_fixture.yaml
detector:
  params:
    min_area_px: 9
