# Twenty ordinary breakfasts over the 25-object catalog, for the paper's
# large-scale creativity experiment (the paper does not list its 20 setups).
schema_version: 1
breakfasts:
  - {name: milk-in-a-cup,        items: [milk, cup]}
  - {name: cereal-with-milk,     items: [milk, cereal, bowl, spoon]}
  - {name: honey-cereal,         items: [honey, milk, cereal, bowl, spoon]}
  - {name: granola-yogurt,       items: [granola, yogurt, bowl, spoon]}
  - {name: yogurt-berries,       items: [yogurt, berries, bowl, spoon]}
  - {name: toast-butter-jam,     items: [bread, butter, jam, plate, knife]}
  - {name: toast-peanut-butter,  items: [bread, peanut_butter, plate, knife]}
  - {name: cheese-sandwich,      items: [bread, butter, cheese, plate, knife]}
  - {name: coffee-black,         items: [coffee, mug]}
  - {name: coffee-with-milk,     items: [coffee, milk, mug]}
  - {name: tea-with-honey,       items: [tea, honey, mug]}
  - {name: orange-juice-glass,   items: [juice, glass]}
  - {name: fruit-plate,          items: [apple, orange, banana]}
  - {name: apple-and-cheese,     items: [apple, cheese, plate, knife]}
  - {name: continental,          items: [bread, butter, jam, coffee, mug, plate, knife]}
  - {name: granola-milk,         items: [granola, milk, bowl, spoon]}
  - {name: banana-cereal,        items: [banana, milk, cereal, bowl, spoon]}
  - {name: berries-and-juice,    items: [berries, juice, glass]}
  - {name: honey-toast-tea,      items: [bread, honey, plate, knife, tea, mug]}
  - {name: milk-and-banana,      items: [milk, cup, banana]}
