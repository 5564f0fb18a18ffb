# Twelve breakfasts, six of them unconventional (paper, "unconventional
# breakfast setups"): cereal without milk, peanut butter from a bowl, ...
schema_version: 1
breakfasts:
  - {name: dry-cereal,             items: [cereal, bowl]}
  - {name: peanut-butter-bowl,     items: [peanut_butter, bowl, spoon]}
  - {name: yogurt-by-the-spoon,    items: [yogurt, spoon]}
  - {name: apple-and-peanut-butter, items: [apple, peanut_butter, spoon]}
  - {name: cheese-and-jam,         items: [cheese, jam, spoon]}
  - {name: coffee-in-a-glass,      items: [coffee, glass]}
  - {name: milk-in-a-cup,          items: [milk, cup]}
  - {name: toast-butter-jam,       items: [bread, butter, jam, plate, knife]}
  - {name: fruit-plate,            items: [apple, orange, banana]}
  - {name: orange-juice-glass,     items: [juice, glass]}
  - {name: tea-with-honey,         items: [tea, honey, mug]}
  - {name: granola-yogurt,         items: [granola, yogurt, bowl, spoon]}
